// `mocapforge render` (inspect/render.h, docs/render.md): the helpers on known answers
// (contact runs, polyline decimation, XML escaping, facing frames), the SVG of synthetic clips
// parsed by a real XML parser (/usr/bin/python3 xml.etree) with its groups counted against
// the data, and the binary on the demo work directory: output, counts against the labels file,
// exit codes and messages for an unknown clip, a variant out of range and usage errors.
#include "inspect/render.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "features/gait.h"
#include "pipeline/label.h"
#include "tests/support/temp_dir.h"

namespace mocapforge::inspect {
namespace {

namespace fs = std::filesystem;
using pipeline::ClipLabels;
using pipeline::LabelsPath;
using pipeline::ReadLabels;

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Parses an SVG with Python's xml.etree (a real XML parser: a malformed file fails) and
// summarises what the tests count. Returns the summary, or {"error": ...}.
constexpr const char* kSummaryScript = R"PY(
import json, sys
import xml.etree.ElementTree as ET
NS = '{http://www.w3.org/2000/svg}'
try:
    root = ET.parse(sys.argv[1]).getroot()
except ET.ParseError as e:
    print(json.dumps({'error': str(e)})); sys.exit(0)
def by_id(i):
    for el in root.iter():
        if el.get('id') == i: return el
    return None
def count(group, cls=None, tag=None):
    g = by_id(group)
    if g is None: return -1
    n = 0
    for el in g.iter():
        if el is g: continue
        if tag and el.tag != NS + tag: continue
        if cls and cls not in (el.get('class') or '').split(): continue
        n += 1
    return n
traj = by_id('trajectory')
pts = [[float(v) for v in p.split(',')] for p in traj.get('points').split()] if traj is not None else []
def classes(group, first):
    g = by_id(group); out = {}
    if g is None: return out
    for el in g.iter():
        c = (el.get('class') or '').split()
        if c and c[0] == first:
            k = ' '.join(c[1:]); out[k] = out.get(k, 0) + 1
    return out
texts = [''.join(t.itertext()) for t in root.iter(NS + 'text')]
print(json.dumps({
    'root': root.tag, 'width': root.get('width'), 'height': root.get('height'),
    'frames': root.get('data-frames'), 'variant': root.get('data-variant'), 'variants': root.get('data-variants'),
    'title': ''.join(by_id('title').itertext()) if by_id('title') is not None else None,
    'svg_title': root.find(NS + 'title').text if root.find(NS + 'title') is not None else None,
    'groups': [i for i in ['title', 'topdown', 'terrain-map', 'trajectory', 'facing', 'contacts-topdown', 'scale-bar',
                           'axes', 'height-legend', 'sideview', 'heights', 'contact-bars', 'gait-bands', 'segments',
                           'sideview-legend'] if by_id(i) is not None],
    'map_rects': count('terrain-map', tag='rect'),
    'facing': count('facing', cls='facing'),
    'markers': count('contacts-topdown', cls='contact-marker'),
    'marker_classes': classes('contacts-topdown', 'contact-marker'),
    'bars': count('contact-bars', cls='contact-bar'),
    'bar_classes': classes('contact-bars', 'contact-bar'),
    'gait': count('gait-bands', cls='gait'),
    'gait_classes': classes('gait-bands', 'gait'),
    'boundaries': count('segments', cls='segment-boundary'),
    'soles': count('heights', cls='sole'), 'terrains': count('heights', cls='terrain'),
    'trajectory_points': pts,
    'trajectory_source_points': int(traj.get('data-source-points')) if traj is not None else -1,
    'texts': texts,
}))
)PY";

nlohmann::json SummariseSvg(const std::string& svg_path, const ScratchDir& dir) {
  const std::string script = dir / "summary.py";
  const std::string out = dir / "summary.json";
  WriteText(script, kSummaryScript);
  const std::string command = "/usr/bin/python3 " + Quote(script) + " " + Quote(svg_path) + " > " + Quote(out);
  const int status = std::system(command.c_str());
  if (status != 0) return {{"error", "python3 failed: " + std::to_string(status)}};
  return nlohmann::json::parse(ReadText(out), nullptr, false);
}

nlohmann::json SummariseText(const std::string& svg, const ScratchDir& dir) {
  const std::string path = dir / "render.svg";
  WriteText(path, svg);
  return SummariseSvg(path, dir);
}

// ---- helpers ----------------------------------------------------------------------------

TEST(ContactRuns, FindsMaximalRunsPerJointInOrder) {
  // frames:         0  1  2  3  4  5
  // left heel:      1  1  0  0  1  1   -> [0,2) [4,6)
  // left toe:       0  0  0  0  0  0   -> none
  // right heel:     0  1  1  1  0  0   -> [1,4)
  // right toe:      1  1  1  1  1  1   -> [0,6)
  const std::vector<float> c = {1, 0, 0, 1, 1, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 1, 0, 0, 1, 1, 0, 0, 1};
  const std::vector<ContactRun> runs = ContactRuns(c, 6);
  const std::vector<ContactRun> want = {{0, 0, 2}, {0, 4, 6}, {2, 1, 4}, {3, 0, 6}};
  EXPECT_EQ(runs, want);
}

TEST(ContactRuns, SoftValuesCountFromOneHalfAndShortInputGivesNone) {
  const std::vector<float> c = {0.49f, 0.5f, 0.f, 0.f, 0.51f, 0.2f, 0.f, 0.f};
  const std::vector<ContactRun> want = {{0, 1, 2}, {1, 0, 1}};
  EXPECT_EQ(ContactRuns(c, 2), want);
  EXPECT_TRUE(ContactRuns(c, 3).empty());  // fewer values than 3 frames need
  EXPECT_TRUE(ContactRuns({}, 0).empty());
}

TEST(DecimatePolyline, StraightLineKeepsItsEnds) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i <= 100; ++i) p.push_back({i * 2.0, 5.0 + i * 1.0});
  EXPECT_EQ(DecimatePolyline(p, 0.1), (std::vector<int>{0, 100}));
}

TEST(DecimatePolyline, EveryDroppedPointIsWithinToleranceOfTheKeptPolyline) {
  std::vector<Eigen::Vector2d> p;
  for (int i = 0; i < 600; ++i) {
    const double t = i / 100.0;
    p.push_back({300.0 * std::cos(t) + 3.0 * std::sin(7 * t), 200.0 * std::sin(t)});
  }
  for (double tol : {0.0, 0.35, 2.0}) {
    const std::vector<int> kept = DecimatePolyline(p, tol);
    ASSERT_GE(kept.size(), 2u);
    EXPECT_EQ(kept.front(), 0);
    EXPECT_EQ(kept.back(), 599);
    for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
      ASSERT_LT(kept[k], kept[k + 1]);
      const Eigen::Vector2d a = p[static_cast<std::size_t>(kept[k])], b = p[static_cast<std::size_t>(kept[k + 1])];
      for (int i = kept[k] + 1; i < kept[k + 1]; ++i) {
        const Eigen::Vector2d q = p[static_cast<std::size_t>(i)] - a, d = b - a;
        const double t = std::clamp(q.dot(d) / d.squaredNorm(), 0.0, 1.0);
        EXPECT_LE((q - t * d).norm(), tol + 1e-9) << "point " << i << " tolerance " << tol;
      }
    }
    if (tol == 0.0) {
      EXPECT_EQ(kept.size(), 600u);  // a curve: nothing is exactly on a chord
    }
    if (tol == 2.0) {
      EXPECT_LT(kept.size(), 120u);
    }
  }
  EXPECT_EQ(DecimatePolyline(std::span<const Eigen::Vector2d>(p).first(1), 1.0), (std::vector<int>{0}));
  EXPECT_TRUE(DecimatePolyline({}, 1.0).empty());
}

TEST(EscapeXml, EscapesMarkupAndReplacesWhatXmlCannotHold) {
  EXPECT_EQ(EscapeXml("a&b<c>d\"e'f"), "a&amp;b&lt;c&gt;d&quot;e&apos;f");
  EXPECT_EQ(EscapeXml("tab\there\nline"), "tab\there\nline");
  EXPECT_EQ(EscapeXml(std::string("nul\0bell\x07", 9)), "nul?bell?");
  EXPECT_EQ(EscapeXml("caf\xC3\xA9 \xE2\x86\x92 \xF0\x9F\x98\x80"), "caf\xC3\xA9 \xE2\x86\x92 \xF0\x9F\x98\x80");
  EXPECT_EQ(EscapeXml("bad \xC3 end"), "bad ? end");  // truncated sequence
  EXPECT_EQ(EscapeXml("\xC0\xAF"), "??");             // overlong '/'
  EXPECT_EQ(EscapeXml("\xED\xA0\x80"), "???");        // surrogate
  EXPECT_EQ(EscapeXml("\xFF\xFE"), "??");
}

TEST(FacingFrames, OneArrowEveryHalfSecondFromFrameZero) {
  EXPECT_EQ(FacingFrames(600, 60.0, 0.5).size(), 20u);
  EXPECT_EQ(FacingFrames(601, 60.0, 0.5).size(), 21u);
  EXPECT_EQ(FacingFrames(61, 120.0, 0.5), (std::vector<int>{0, 60}));
  EXPECT_EQ(FacingFrames(3, 1.0, 0.1), (std::vector<int>{0, 1, 2}));  // at least one frame apart
}

// ---- RenderSvg on synthetic clips ------------------------------------------------------

// A walk around a circle of radius 2 m in 10 s at 60 fps: alternating heel and toe contacts,
// gait stand -> walk -> jog, on a map sloping along x, in three segments.
RenderClip CircleClip(int frames = 600) {
  RenderClip c;
  c.id = "walk <&> \"circle\" 'x'";
  c.source = "/data/captures/walk & turn <1>.bvh";
  c.clip_file = "/work/clips/circle.h5";
  c.fps = 60.0;
  c.frames = frames;
  for (int f = 0; f < frames; ++f) {
    const double a = 2.0 * M_PI * f / frames;
    const Eigen::Vector2d p(2.0 * std::cos(a), 2.0 * std::sin(a));
    c.root_xz.push_back(p);
    c.facing_xz.push_back({-std::sin(a), std::cos(a)});
    const double step = std::fmod(f / 30.0, 2.0);  // a stride every 0.5 s per foot
    for (int j = 0; j < 4; ++j) {
      const double side = j < 2 ? 0.1 : -0.1;
      const Eigen::Vector2d q = p * (1.0 + side / 2.0);
      c.joints.push_back({q.x(), (j % 2 ? 0.05 : 0.1) + 0.1 * std::max(0.0, std::sin(M_PI * step)), q.y()});
      const bool left = j < 2;
      const bool down = left ? step < 1.2 : (step >= 1.0 || step < 0.2);
      c.contacts.push_back(down ? 1.0f : 0.0f);
    }
    const int g = f < 100 ? 0 : (f < 400 ? 1 : 2);
    for (int k = 0; k < 5; ++k) c.gait.push_back(k == g ? 0.8f : 0.05f);
    for (int j = 0; j < 4; ++j) c.feet_terrain_m.push_back(0.1 * c.joints.back().x());
  }
  c.sole_offset_m = {0.1, 0.05, 0.1, 0.05};
  c.terrain_mode = "fit";
  c.terrain_file = "/work/clips/circle.terrain.h5";
  c.variant = 1;
  c.variants = 3;
  c.map_width = 60;
  c.map_depth = 50;
  c.map_origin_x = -3.0;
  c.map_origin_z = -2.5;
  c.map_cell_m = 0.1;
  for (int z = 0; z < c.map_depth; ++z) {
    for (int x = 0; x < c.map_width; ++x) c.map_heights.push_back(static_cast<float>(0.1 * (-3.0 + 0.1 * x)));
  }
  c.map_heights[0] = NAN;  // a cell without terrain
  c.segments = {{60, 250, false, "map_000_hills.txt at (1, 2)"},
                {250, 420, true, "plane at 0.1 m"},
                {420, 549, false, "fitted <&>"}};
  return c;
}

using Counts = std::map<std::string, int>;

int GaitRuns(const RenderClip& c) {
  int runs = 0, last = -1;
  for (int f = 0; f < c.frames; ++f) {
    const int g = features::DominantGait(std::span<const float>(c.gait).subspan(static_cast<std::size_t>(f) * 5, 5));
    runs += g != last;
    last = g;
  }
  return runs;
}

TEST(RenderSvg, IsWellFormedXmlWithEveryGroupCountedAgainstTheData) {
  const RenderClip c = CircleClip();
  ASSERT_TRUE(c.Check().ok()) << c.Check().message();
  const RenderOptions o;
  const std::string svg = RenderSvg(c, o);
  ScratchDir dir;
  const nlohmann::json s = SummariseText(svg, dir);
  ASSERT_FALSE(s.contains("error")) << s.dump();
  EXPECT_EQ(s["root"], "{http://www.w3.org/2000/svg}svg");
  EXPECT_EQ(s["groups"].size(), 15u) << s["groups"].dump();
  EXPECT_EQ(s["frames"], "600");
  EXPECT_EQ(s["variant"], "1");
  EXPECT_EQ(s["variants"], "3");

  const std::vector<ContactRun> runs = ContactRuns(c.contacts, c.frames);
  ASSERT_GT(runs.size(), 20u);
  EXPECT_EQ(s["markers"], runs.size());
  EXPECT_EQ(s["bars"], runs.size());
  Counts per_joint;
  const char* names[] = {"left heel", "left toe", "right heel", "right toe"};
  for (const ContactRun& r : runs) ++per_joint[names[r.joint]];
  EXPECT_EQ(s["marker_classes"].get<Counts>(), per_joint);
  EXPECT_EQ(s["bar_classes"].get<Counts>(), per_joint);
  EXPECT_EQ(s["facing"], 20);
  EXPECT_EQ(s["gait"], GaitRuns(c));
  EXPECT_EQ(s["gait_classes"].get<Counts>(), (Counts{{"stand", 1}, {"walk", 1}, {"jog", 1}}));
  EXPECT_EQ(s["boundaries"], 4);  // 60, 250, 420, 549
  EXPECT_EQ(s["soles"], 4);
  EXPECT_EQ(s["terrains"], 4);
  EXPECT_GT(s["map_rects"].get<int>(), 10);

  // The trajectory: every frame went in; what was kept lies on the circle (in pixels, the
  // circle's centre is the mean of points spread evenly around it), decimated.
  EXPECT_EQ(s["trajectory_source_points"], 600);
  const auto& pts = s["trajectory_points"];
  ASSERT_GT(pts.size(), 30u);
  EXPECT_LT(pts.size(), 300u);
  double cx = 0, cy = 0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) cx += pts[i][0].get<double>(), cy += pts[i][1].get<double>();
  (void)cx;
  double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
  for (const auto& p : pts) {
    lo_x = std::min(lo_x, p[0].get<double>()), hi_x = std::max(hi_x, p[0].get<double>());
    lo_y = std::min(lo_y, p[1].get<double>()), hi_y = std::max(hi_y, p[1].get<double>());
  }
  const double r = 0.25 * ((hi_x - lo_x) + (hi_y - lo_y));
  EXPECT_NEAR(hi_x - lo_x, hi_y - lo_y, 1.0);  // equal scale on both axes
  for (const auto& p : pts) {
    EXPECT_NEAR(std::hypot(p[0].get<double>() - 0.5 * (lo_x + hi_x), p[1].get<double>() - 0.5 * (lo_y + hi_y)), r, 1.0);
  }
  // Starts at frame 0: (2, 0) m is the rightmost point, at mid height.
  EXPECT_NEAR(pts[0][0].get<double>(), hi_x, 0.1);
  EXPECT_NEAR(pts[0][1].get<double>(), 0.5 * (lo_y + hi_y), 1.0);

  // Text came through escaped and reads back as given.
  const std::string title = s["title"];
  EXPECT_NE(title.find(c.id), std::string::npos) << title;
  EXPECT_NE(title.find(c.source), std::string::npos) << title;
  EXPECT_NE(title.find("600 frames at 60 fps"), std::string::npos) << title;
  EXPECT_NE(title.find("variant 1 of 3"), std::string::npos) << title;
  EXPECT_NE(svg.find("walk &lt;&amp;&gt; &quot;circle&quot; &apos;x&apos;"), std::string::npos);
  bool found_segment_label = false;
  for (const auto& t : s["texts"]) found_segment_label |= t.get<std::string>().find("fitted <&>") != std::string::npos;
  EXPECT_TRUE(found_segment_label);

  // Small: a 10 s clip stays well under 200 kB.
  EXPECT_LT(svg.size(), 200000u) << svg.size();
}

TEST(RenderSvg, FlatFloorIsOneColourWithAFlatLegend) {
  RenderClip c = CircleClip(300);
  c.terrain_mode = "floor";
  c.terrain_file.clear();
  c.variant = 0;
  c.variants = 1;
  c.map_width = c.map_depth = 0;
  c.map_heights.clear();
  c.segments.clear();
  c.floor_m = 0.02;
  c.feet_terrain_m.assign(static_cast<std::size_t>(c.frames) * 4, 0.02);
  ASSERT_TRUE(c.Check().ok()) << c.Check().message();
  ScratchDir dir;
  const nlohmann::json s = SummariseText(RenderSvg(c, RenderOptions{}), dir);
  ASSERT_FALSE(s.contains("error")) << s.dump();
  EXPECT_EQ(s["map_rects"], 1);
  EXPECT_EQ(s["boundaries"], 0);
  EXPECT_EQ(s["facing"], 10);
  EXPECT_EQ(s["markers"], ContactRuns(c.contacts, c.frames).size());
  bool flat_legend = false;
  for (const auto& t : s["texts"]) flat_legend |= t.get<std::string>() == "0.02 m (flat)";
  EXPECT_TRUE(flat_legend);
  EXPECT_NE(s["title"].get<std::string>().find("flat floor estimate at 0.02 m"), std::string::npos);
}

TEST(RenderSvg, StandingStillAndOneFrameStillRender) {
  RenderClip c = CircleClip(1);
  c.segments.clear();
  c.root_xz[0] = {0, 0};
  ScratchDir dir;
  const nlohmann::json s = SummariseText(RenderSvg(c, RenderOptions{}), dir);
  ASSERT_FALSE(s.contains("error")) << s.dump();
  EXPECT_EQ(s["facing"], 1);
  EXPECT_EQ(s["trajectory_points"].size(), 1u);
}

TEST(RenderClipCheck, NamesEveryInconsistentSize) {
  RenderClip c = CircleClip(100);
  c.contacts.pop_back();
  c.map_heights.pop_back();
  c.variant = 3;
  const Status s = c.Check();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("contacts has 4 values per frame"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("map_heights"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("0 <= variant < variants"), std::string::npos) << s.message();
}

// ---- the binary on the demo work directory ------------------------------------------------

int RunCli(const std::string& args, const ScratchDir& dir, std::string* err) {
  const std::string err_path = dir / "stderr.txt";
  const std::string command =
      Quote(MOCAPFORGE_BINARY) + " " + args + " > " + Quote(dir / "stdout.txt") + " 2> " + Quote(err_path);
  const int status = std::system(command.c_str());
  *err = ReadText(err_path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The demo config with absolute paths, its work and output directories in `dir`; `terrain`
// replaces its [terrain] table.
std::string DemoConfig(const ScratchDir& dir, const std::string& terrain) {
  const std::string samples = MOCAPFORGE_SAMPLES_DIR;
  std::string text =
      "[input]\nfiles = [\"" + samples + "/cmu/*.bvh\"]\nprofile = \"" + samples +
      "/profiles/cmu31.toml\"\nfps = 60\nmirror = true\n[labels]\ncontact_velocity = 0.15\ncontact_height = 0.05\n" +
      terrain + "\n[output]\ndir = \"" + (dir / "out") + "\"\nwork = \"" + (dir / "work") + "\"\n";
  const std::string path = dir / "demo.toml";
  WriteText(path, text);
  return path;
}

class RenderCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    config_ = DemoConfig(*dir_, "[terrain]\nmode = \"flat\"");
    std::string err;
    build_code_ = RunCli("build " + Quote(config_) + " -j 1 --quiet", *dir_, &err);
    build_err_ = err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(build_code_, 0) << build_err_; }
  static ScratchDir* dir_;
  static std::string config_;
  static int build_code_;
  static std::string build_err_;
};
ScratchDir* RenderCli::dir_ = nullptr;
std::string RenderCli::config_;
int RenderCli::build_code_ = -1;
std::string RenderCli::build_err_;

TEST_F(RenderCli, WritesAnSvgWhoseMarkersAreTheContactRunsOfTheLabelsFile) {
  for (const std::string id : {"01_01_excerpt", "01_01_excerpt~mirror"}) {
    const std::string out = *dir_ / (id + ".svg");
    std::string err;
    ASSERT_EQ(RunCli("render " + Quote(config_) + " --clip " + Quote(id) + " -o " + Quote(out), *dir_, &err), 0) << err;
    EXPECT_NE(err.find("render: " + id), std::string::npos) << err;
    ClipLabels labels;
    ASSERT_TRUE(ReadLabels(LabelsPath(*dir_ / "work", id), &labels).ok());
    const std::size_t runs = ContactRuns(labels.contacts, labels.frames).size();
    ASSERT_GT(runs, 10u);
    ScratchDir tmp;
    const nlohmann::json s = SummariseSvg(out, tmp);
    ASSERT_FALSE(s.contains("error")) << s.dump();
    EXPECT_EQ(s["markers"], runs);
    EXPECT_EQ(s["bars"], runs);
    EXPECT_EQ(s["frames"], std::to_string(labels.frames));
    EXPECT_EQ(s["trajectory_source_points"], labels.frames);
    EXPECT_EQ(s["facing"], FacingFrames(labels.frames, 60.0, 0.5).size());
    EXPECT_EQ(s["soles"], 4);
    EXPECT_NE(s["title"].get<std::string>().find("01_01_excerpt.bvh"), std::string::npos);
    EXPECT_LT(fs::file_size(out), 200000u);
  }
}

TEST_F(RenderCli, UnknownClipIsExitThreeNamingTheFileAndTheClipsThereAre) {
  std::string err;
  EXPECT_EQ(RunCli("render " + Quote(config_) + " --clip nope -o " + Quote(*dir_ / "x.svg"), *dir_, &err), 3);
  EXPECT_NE(err.find(*dir_ / "work/clips/nope.h5"), std::string::npos) << err;
  EXPECT_NE(err.find("01_01_excerpt, 01_01_excerpt~mirror"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(*dir_ / "x.svg"));
  EXPECT_EQ(RunCli("render " + Quote(config_) + " --clip ../demo -o " + Quote(*dir_ / "x.svg"), *dir_, &err), 3);
  EXPECT_EQ(err.find("\n"), err.size() - 1) << "one line: " << err;
}

TEST_F(RenderCli, VariantOutOfRangeIsExitThreeNamingTheTerrainFile) {
  std::string err;
  for (const std::string v : {"1", "-1", "70000"}) {
    EXPECT_EQ(
        RunCli("render " + Quote(config_) + " --clip 01_01_excerpt --variant " + v + " -o " + Quote(*dir_ / "x.svg"),
               *dir_, &err),
        3)
        << v;
    EXPECT_NE(err.find("01_01_excerpt.terrain.h5"), std::string::npos) << err;
    EXPECT_NE(err.find("out of range"), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists(*dir_ / "x.svg"));
}

TEST_F(RenderCli, UsageErrorsAreExitTwo) {
  std::string err;
  const std::string c = Quote(config_);
  EXPECT_EQ(RunCli("render " + c + " -o " + Quote(*dir_ / "x.svg"), *dir_, &err), 2) << "no --clip";
  EXPECT_EQ(RunCli("render " + c + " --clip 01_01_excerpt", *dir_, &err), 2) << "no -o";
  EXPECT_EQ(RunCli("render " + c + " --clip 01_01_excerpt --variant two -o x.svg", *dir_, &err), 2) << "not a number";
  EXPECT_EQ(RunCli("render --clip 01_01_excerpt -o x.svg", *dir_, &err), 2) << "no config";
  EXPECT_EQ(RunCli("render " + Quote(*dir_ / "missing.toml") + " --clip 01_01_excerpt -o x.svg", *dir_, &err), 2);
  EXPECT_NE(err.find("missing.toml"), std::string::npos) << err;
  EXPECT_EQ(RunCli("render --help", *dir_, &err), 0);
}

TEST_F(RenderCli, UnwritableOutputIsExitFourNamingIt) {
  std::string err;
  const std::string out = *dir_ / "no/such/dir/x.svg";
  EXPECT_EQ(RunCli("render " + Quote(config_) + " --clip 01_01_excerpt -o " + Quote(out), *dir_, &err), 4);
  EXPECT_NE(err.find("no/such/dir"), std::string::npos) << err;
}

// Fitted terrain: variants, a height map and segments come from WORK/clips/<id>.terrain.h5.
TEST(RenderCliFit, RendersEveryVariantOfFittedTerrainAndRejectsTheNext) {
  ScratchDir dir;
  const std::string config = DemoConfig(
      dir, "[terrain]\nmode = \"fit\"\nvariants = 3\npatch_count = 500\ngenerated = 2\nflat_threshold_m = 0.0");
  std::string err;
  ASSERT_EQ(RunCli("build " + Quote(config) + " -j 1 --quiet", dir, &err), 0) << err;
  ASSERT_TRUE(fs::exists(dir / "work/clips/01_01_excerpt.terrain.h5"));
  int variants = 0;
  for (int v = 0; v < 3; ++v) {
    const std::string out = dir / ("v" + std::to_string(v) + ".svg");
    if (RunCli("render " + Quote(config) + " --clip 01_01_excerpt --variant " + std::to_string(v) + " -o " + Quote(out),
               dir, &err) != 0) {
      EXPECT_NE(err.find("out of range"), std::string::npos) << err;
      break;
    }
    ++variants;
    ScratchDir tmp;
    const nlohmann::json s = SummariseSvg(out, tmp);
    ASSERT_FALSE(s.contains("error")) << s.dump();
    EXPECT_EQ(s["variant"], std::to_string(v));
    EXPECT_GT(s["map_rects"].get<int>(), 1);
    EXPECT_GE(s["boundaries"].get<int>(), 2);
    EXPECT_NE(s["title"].get<std::string>().find("terrain: fit, variant " + std::to_string(v) + " of "),
              std::string::npos);
  }
  ASSERT_GE(variants, 1);
  EXPECT_EQ(RunCli("render " + Quote(config) + " --clip 01_01_excerpt --variant " + std::to_string(variants) + " -o " +
                       Quote(dir / "x.svg"),
                   dir, &err),
            3);
  EXPECT_NE(err.find("01_01_excerpt.terrain.h5"), std::string::npos) << err;
}

}  // namespace
}  // namespace mocapforge::inspect
