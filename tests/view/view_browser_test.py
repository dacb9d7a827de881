#!/usr/bin/python3
"""`mocapforge view` pages and the report linking them, opened in a real browser (docs/view.md).

Builds the demo from a copy of samples/ and a work directory of one small Bandai capture
(tests/data/view/, with a .labels.csv annotation written beside the copy), writes viewer pages,
opens them in headless Chromium and checks what the page wrote into its DOM (#errors, #status:
pixel counts and a hash of the 3D canvas, contact joints lit, trajectory samples, bones) against
the work directory's labels, and decodes the screenshots (PNG, zlib) to check they are not blank
and that two frames differ. The same for `mocapforge report --renders`: its viewer links lead to
pages that play. If Chromium is missing or cannot start, the test fails with that message.

usage: view_browser_test.py --binary MOCAPFORGE --samples DIR --data DIR --scratch DIR
"""
import argparse
import base64
import html.parser
import json
import os
import shutil
import struct
import subprocess
import sys
import unittest
import urllib.parse
import zlib

import h5py
import numpy as np

ARGS = None
DEMO_CLIP = 'cmu-01_01_excerpt'
BANDAI_BVH = 'dataset-2_run_active_002.bvh'
BANDAI_CLIP = 'captures-dataset-2_run_active_002'
CANVAS_BG = (238, 242, 245)
# The annotation written beside the Bandai copy: stand for the first 0.6 s, then jog.
BANDAI_LABELS_CSV = 'start,end,label\n0,0.6,stand\n0.6,99,jog\n'


def run(args, cwd=None, timeout=600):
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def mocapforge(*args, cwd=None):
    return run([ARGS.binary] + list(args), cwd=cwd)


# ---- Chromium ----

CHROMIUM = shutil.which('chromium')
_profiles = [0]


def chromium(url, *mode):
    """Runs headless Chromium on url with the extra flags `mode`; returns stdout. Fails (never
    skips) when Chromium is missing or does not start."""
    if CHROMIUM is None:
        raise AssertionError('chromium is not installed (run.sh installs Debian\'s chromium); '
                             'the browser test cannot run')
    _profiles[0] += 1
    profile = os.path.join(ARGS.scratch, 'chromium-profile-%d' % _profiles[0])
    command = [CHROMIUM, '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
               '--disable-component-update', '--disable-sync', '--no-first-run', '--user-data-dir=' + profile,
               '--window-size=1200,800'] + list(mode) + [url]
    try:
        r = run(command, timeout=120)
    except subprocess.TimeoutExpired:
        raise AssertionError('chromium did not finish within 120 s: ' + ' '.join(command))
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    if r.returncode != 0:
        raise AssertionError('chromium cannot start (exit %d): %s\n%s' %
                             (r.returncode, ' '.join(command), r.stderr[-2000:]))
    return r.stdout


class Dom(html.parser.HTMLParser):
    """The attributes of #status, the text of #errors and every <a href> of a dumped DOM."""

    def __init__(self, text):
        super().__init__()
        self.status, self.errors, self.links, self._in_errors = None, None, [], False
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get('id') == 'status':
            self.status = a
        if a.get('id') == 'errors':
            self._in_errors, self.errors = True, ''
        if tag == 'a' and 'href' in a:
            self.links.append(a)

    def handle_endtag(self, tag):
        if tag == 'pre':
            self._in_errors = False

    def handle_data(self, data):
        if self._in_errors:
            self.errors += data


def open_page(path, fragment):
    url = 'file://' + os.path.abspath(path) + fragment
    dom = Dom(chromium(url, '--virtual-time-budget=4000', '--dump-dom'))
    if dom.status is None:
        raise AssertionError(url + ': the dumped DOM has no #status')
    return dom


def screenshot(path, fragment, name):
    png = os.path.join(ARGS.scratch, name + '.png')
    if os.path.exists(png):
        os.remove(png)
    chromium('file://' + os.path.abspath(path) + fragment, '--virtual-time-budget=4000', '--screenshot=' + png)
    if not os.path.exists(png):
        raise AssertionError('chromium wrote no screenshot ' + png)
    return decode_png(png)


# ---- PNG (8-bit RGB/RGBA, non-interlaced, as Chromium writes it) ----

def decode_png(path):
    data = open(path, 'rb').read()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', path + ': not a PNG'
    pos, idat, width = 8, b'', None
    while pos < len(data):
        length, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b'IHDR':
            width, height, depth, colour, _, _, interlace = struct.unpack('>IIBBBBB', body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, 'unsupported PNG %s' % path
            channels = 3 if colour == 2 else 4
        elif kind == b'IDAT':
            idat += body
        pos += 12 + length
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(height, 1 + width * channels)
    out = np.zeros((height, width * channels), dtype=np.int32)
    prior = np.zeros(width * channels, dtype=np.int32)
    for y in range(height):
        f, row = raw[y, 0], raw[y, 1:].astype(np.int32)
        if f == 0:
            cur = row
        elif f == 2:
            cur = (row + prior) & 255
        elif f == 1:  # sub: a running sum per channel
            cur = (np.cumsum(row.reshape(width, channels), axis=0) & 255).reshape(-1)
        else:
            cur = row.copy()
            for x in range(width * channels):
                a = cur[x - channels] if x >= channels else 0
                b = prior[x]
                if f == 3:
                    cur[x] = (cur[x] + ((a + b) >> 1)) & 255
                else:
                    c = prior[x - channels] if x >= channels else 0
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                    cur[x] = (cur[x] + pred) & 255
        out[y] = cur
        prior = cur
    return out.reshape(height, width, channels)[:, :, :3]


def canvas_region(image, status):
    x, y, w, h = (int(v) for v in status['data-rect'].split(','))
    return image[y + 2:y + h - 2, x + 2:x + w - 2]


# ---- the work directories, built once ----

def build_work_dirs():
    shutil.rmtree(ARGS.scratch, ignore_errors=True)
    os.makedirs(ARGS.scratch)
    demo = os.path.join(ARGS.scratch, 'demo')
    shutil.copytree(ARGS.samples, os.path.join(demo, 'samples'))
    r = mocapforge('build', 'samples/demo.toml', '-j2', '--quiet', cwd=demo)
    assert r.returncode == 0, 'demo build failed: ' + r.stderr
    bandai = os.path.join(ARGS.scratch, 'bandai')
    os.makedirs(os.path.join(bandai, 'captures'))
    shutil.copy(os.path.join(ARGS.data, BANDAI_BVH), os.path.join(bandai, 'captures'))
    with open(os.path.join(bandai, 'captures', BANDAI_BVH[:-4] + '.labels.csv'), 'w') as f:
        f.write(BANDAI_LABELS_CSV)
    with open(os.path.join(bandai, 'bandai.toml'), 'w') as f:
        f.write('[input]\nfiles = ["captures/*.bvh"]\nprofile = "auto"\nfps = 60\n'
                '[terrain]\nmode = "flat"\n[output]\ndir = "out"\nwork = "work"\n')
    r = mocapforge('build', 'bandai.toml', '-j2', '--quiet', cwd=bandai)
    assert r.returncode == 0, 'Bandai build failed: ' + r.stderr
    # The same capture ingested and labelled only: no terrain file, the floor plane.
    floor = os.path.join(ARGS.scratch, 'floor')
    shutil.copytree(os.path.join(bandai, 'captures'), os.path.join(floor, 'captures'))
    shutil.copy(os.path.join(bandai, 'bandai.toml'), floor)
    for stage in ('ingest', 'label'):
        r = mocapforge(stage, 'bandai.toml', '--quiet', cwd=floor)
        assert r.returncode == 0, 'Bandai %s failed: %s' % (stage, r.stderr)
    return demo, bandai, floor


def labels(work_clips, clip):
    with h5py.File(os.path.join(work_clips, clip + '.labels.h5'), 'r') as f:
        return f['contacts'][:], f['gait'][:]


def page_data(path):
    text = open(path, encoding='utf-8').read()
    start = text.index('<script type="application/json" id="clip-data">') + len(
        '<script type="application/json" id="clip-data">')
    return json.loads(text[start:text.index('</script>', start)])


class ViewerPages(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.demo, cls.bandai, cls.floor = build_work_dirs()

    def write_view(self, cwd, config, clip, out, *extra):
        r = mocapforge('view', config, '--clip', clip, '-o', out, *extra, cwd=cwd)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn('view: ' + clip, r.stderr)
        return os.path.join(cwd, out)

    def check_frame(self, page, frame, contacts, joints):
        """Opens page#frame=N; checks the DOM the page wrote against the labels."""
        dom = open_page(page, '#frame=%d' % frame)
        s = dom.status
        self.assertEqual(dom.errors, '', page + ': the page logged errors')
        self.assertEqual(s.get('data-ready'), '1', page + ': never drew a paused frame')
        self.assertEqual(int(s['data-frame']), frame)
        self.assertGreater(int(s['data-nonbg']), 0.05 * int(s['data-pixels']), 'the 3D canvas is nearly blank')
        self.assertGreater(int(s['data-timeline-nonbg']), 10000, 'the timeline is nearly blank')
        self.assertEqual(int(s['data-samples']), 12, 'trajectory samples drawn')
        self.assertEqual(int(s['data-bones']), joints - 1, 'bones drawn (every joint but the hips)')
        down = [int(v >= 0.5) for v in contacts[frame]]
        self.assertEqual(int(s['data-contacts']), sum(b << j for j, b in enumerate(down)))
        self.assertEqual(int(s['data-lit']), sum(down), 'contact joints lit = joints in contact')
        return dom

    def check_clip(self, page, contacts, joints, later, name):
        first = self.check_frame(page, 0, contacts, joints)
        second = self.check_frame(page, later, contacts, joints)
        self.assertNotEqual(first.status['data-hash'], second.status['data-hash'],
                            'frame 0 and frame %d render the same' % later)
        a = canvas_region(screenshot(page, '#frame=0', name + '-0'), first.status)
        b = canvas_region(screenshot(page, '#frame=%d' % later, name + '-%d' % later), second.status)
        drawn = np.any(a != np.array(CANVAS_BG), axis=2).mean()
        self.assertGreater(drawn, 0.05, 'the screenshot of the 3D canvas is nearly blank')
        changed = np.any(a != b, axis=2).mean()
        self.assertGreater(changed, 0.01, 'the screenshots of two frames hardly differ')

    def test_demo_clip_plays_over_fitted_terrain(self):
        page = self.write_view(self.demo, 'samples/demo.toml', DEMO_CLIP, 'demo.html')
        data = page_data(page)
        self.assertEqual(data['terrain']['mode'], 'fit')
        self.assertIsNotNone(data['terrain']['map'], 'a fitted clip carries its height map')
        contacts, _ = labels(os.path.join(self.demo, 'work/demo/clips'), DEMO_CLIP)
        self.assertEqual(data['frames'], len(contacts))
        self.check_clip(page, contacts, len(data['joints']), 300, 'demo')

    def test_terrain_variants_render_differently(self):
        v0 = self.write_view(self.demo, 'samples/demo.toml', DEMO_CLIP, 'v0.html')
        v5 = self.write_view(self.demo, 'samples/demo.toml', DEMO_CLIP, 'v5.html', '--variant', '5')
        self.assertNotEqual(page_data(v0)['terrain']['map'], page_data(v5)['terrain']['map'])
        self.assertNotEqual(open_page(v0, '#frame=250').status['data-hash'],
                            open_page(v5, '#frame=250').status['data-hash'])

    def test_bandai_clip_with_annotated_gait(self):
        page = self.write_view(self.bandai, 'bandai.toml', BANDAI_CLIP, 'bandai.html')
        data = page_data(page)
        self.assertEqual([g['name'] for g in data['gait']], ['labels-csv', 'automatic'])
        contacts, gait = labels(os.path.join(self.bandai, 'work/clips'), BANDAI_CLIP)
        stored = np.frombuffer(base64.b64decode(data['gait'][0]['classes_u8']), dtype=np.uint8)
        self.assertTrue(np.array_equal(stored, gait.argmax(axis=1)), 'the band shows the labels\' gait')
        self.assertEqual(stored[0], 0)  # stand, as annotated
        self.assertEqual(stored[-1], 2)  # jog
        self.assertNotIn('Root', ' '.join(data['joints']), 'joints above the hips are not drawn')
        self.check_clip(page, contacts, len(data['joints']), 40, 'bandai')

    def test_clip_without_terrain_file_stands_on_the_floor_plane(self):
        page = self.write_view(self.floor, 'bandai.toml', BANDAI_CLIP, 'floor.html')
        data = page_data(page)
        self.assertEqual(data['terrain']['mode'], 'floor')
        self.assertIsNone(data['terrain']['map'])
        contacts, _ = labels(os.path.join(self.floor, 'work/clips'), BANDAI_CLIP)
        dom = self.check_frame(page, 60, contacts, len(data['joints']))
        self.assertGreater(int(dom.status['data-cells']), 100, 'plane tiles drawn around the character')

    def test_report_links_pages_that_play(self):
        renders = os.path.join(self.demo, 'renders')
        os.makedirs(renders, exist_ok=True)
        for clip in (DEMO_CLIP, DEMO_CLIP + '~mirror'):
            r = mocapforge('render', 'samples/demo.toml', '--clip', clip, '-o', 'renders/%s.svg' % clip, cwd=self.demo)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.write_view(self.demo, 'samples/demo.toml', clip, 'renders/%s.html' % clip)
        r = mocapforge('report', 'out/demo', '-o', 'report.html', '--renders', 'renders', cwd=self.demo)
        self.assertEqual(r.returncode, 0, r.stderr)
        report = os.path.join(self.demo, 'report.html')
        dom = Dom(chromium('file://' + report, '--virtual-time-budget=3000', '--dump-dom'))
        viewer_links = [a['href'] for a in dom.links if a.get('class') == 'viewer']
        self.assertEqual(len(viewer_links), 2, 'one viewer link per embedded render')
        image = screenshot(report, '', 'report')
        self.assertGreater(np.any(image != 255, axis=2).mean(), 0.05, 'the report screenshot is nearly blank')
        contacts, _ = labels(os.path.join(self.demo, 'work/demo/clips'), DEMO_CLIP)
        for href in viewer_links:
            self.assertTrue(href.startswith('file:///'), href)
            path = urllib.parse.unquote(href[len('file://'):])
            self.assertTrue(os.path.isfile(path), href)
            a, b = open_page(path, '#frame=0'), open_page(path, '#frame=200')
            self.assertEqual(a.errors + b.errors, '')
            self.assertNotEqual(a.status['data-hash'], b.status['data-hash'])

    def test_bad_arguments(self):
        r = mocapforge('view', 'samples/demo.toml', '--clip', 'no-such-clip', '-o', 'x.html', cwd=self.demo)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--clip 'no-such-clip': no such clip", r.stderr)
        self.assertIn(DEMO_CLIP + '~mirror', r.stderr, 'the message lists the clips there are')
        r = mocapforge('view', 'samples/demo.toml', '--clip', DEMO_CLIP, '-o', 'samples/demo.toml/x.html',
                       cwd=self.demo)
        self.assertEqual(r.returncode, 4, r.stderr)
        self.assertIn('Not a directory', r.stderr, 'the system\'s reason')
        r = mocapforge('view', 'samples/demo.toml', '--clip', DEMO_CLIP, '--variant', '10', '-o', 'x.html',
                       cwd=self.demo)
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn('out of range', r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.demo, 'x.html')))


if __name__ == '__main__':
    parser = argparse.ArgumentParser()
    for name in ('binary', 'samples', 'data', 'scratch'):
        parser.add_argument('--' + name, required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
