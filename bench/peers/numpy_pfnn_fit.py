#!/usr/bin/python3
"""PFNN's terrain patch scoring in numpy: the peer of terrain_peer.cc in run.sh.

    /usr/bin/python3 numpy_pfnn_fit.py DUMP_DIR [--mode pfnn|sources] [--reps R]
                                       [--segments N] [--pfnn-weights]

DUMP_DIR is what `terrain_peer --dump DUMP_DIR` wrote: the six heightmaps, the 20,000
placements and the foot points of each segment (terrain_peer.cc lists the files).

What PFNN did (Holden et al. 2017; its generate_patches.py and generate_database.py, read
for the method, this code is our own):
 1. offline, once: cut square patches out of the heightmaps at random positions and rotations
    and keep them as one float32 array [patches][128][128];
 2. per locomotion segment: look the foot-down and foot-up points up in every patch at once
    (bilinear, the same index arrays for all patches, since the rotation is baked into the
    patch), subtract the mean heights, add the penalty for feet up below the terrain, and take
    the best 10 with np.argsort.

--mode pfnn (default) does exactly that. Step 1 samples the placements of terrain_peer
(129 x 129 samples = 128 x 128 cells, bilinear on the source map) and is not timed (it is
PFNN's offline step; cached as DUMP_DIR/patches.npy). Points outside a patch are clamped to
its edge, as PFNN's np.clip.
--mode sources skips the patch array: every placement's transform is applied to the points
(the (placements x points) coordinates computed per segment) and the source maps are sampled
directly, which is what mocapforge's FitSegment does with rays.

The score is mocapforge's (terrain/terrain_fit.h), which is PFNN's with the contact term
weighted 1 instead of 0.1 (--pfnn-weights for 0.1), so the top 10 can be compared:
    score = mean(((h_c - mean h_c) - (y_c - mean y_c))^2)
          + mean(max(0, (h_f - mean h_c) - (y_f - mean y_c))^2)
          + mean(max(0, (h_a - mean h_c) - (limit_a - mean y_c))^2)   (airborne; none here)
Prints per segment: fit <impl> <segment> <points> 0 <reps> <median wall s> <median cpu s>
<top-10 indices> (time.perf_counter, time.process_time).
Segments that mocapforge found flat (one plane, no search) are skipped.
"""
import hashlib
import json
import os
import sys
import time

import numpy as np


def load(dump, name):
    return np.load(os.path.join(dump, name))


def bilinear_maps(maps, src, x, z, cell, origins):
    """Bilinear height of maps[src] at source-frame (x, z); arrays of one shape."""
    _, depth, width = maps.shape
    ox = origins[src, 0]
    oz = origins[src, 1]
    fx = np.clip((x - ox) / cell, 0.0, width - 1.0)
    fz = np.clip((z - oz) / cell, 0.0, depth - 1.0)
    ix = np.minimum(fx.astype(np.intp), width - 2)
    iz = np.minimum(fz.astype(np.intp), depth - 2)
    ax = fx - ix
    az = fz - iz
    flat = maps.reshape(-1)
    base = (src * depth + iz) * width + ix
    h00 = flat[base]
    h10 = flat[base + 1]
    h01 = flat[base + width]
    h11 = flat[base + width + 1]
    return (1 - az) * ((1 - ax) * h00 + ax * h10) + az * ((1 - ax) * h01 + ax * h11)


def build_patches(maps, placements, cell, origins, cells, chunk=200):
    """PFNN's offline step: P[k, i, j] = height at patch point ((i - c/2) cell, (j - c/2) cell)."""
    n = cells + 1
    g = (np.arange(n) - cells // 2) * cell
    px, pz = np.meshgrid(g, g, indexing="ij")
    px = px.reshape(1, -1)
    pz = pz.reshape(1, -1)
    out = np.empty((len(placements), n, n), dtype=np.float32)
    for k0 in range(0, len(placements), chunk):
        p = placements[k0:k0 + chunk]
        src = p[:, 0].astype(np.intp)[:, None]
        c = np.cos(p[:, 3])[:, None]
        s = np.sin(p[:, 3])[:, None]
        x = p[:, 1:2] + c * px + s * pz
        z = p[:, 2:3] - s * px + c * pz
        h = bilinear_maps(maps, np.broadcast_to(src, x.shape), x, z, cell, origins)
        out[k0:k0 + chunk] = h.reshape(-1, n, n)
    return out


def patchfunc(P, xp, cell):
    """Bilinear lookup of patch-frame points xp [n, 2] in every patch: [patches, n]."""
    n = P.shape[1]
    f = xp / cell + (n - 1) // 2
    f = np.clip(f, 0.0, n - 1.0)
    x0 = np.minimum(np.floor(f).astype(np.intp), n - 2)
    a = f - x0
    x1 = x0 + 1
    h0 = P[:, x0[:, 0], x0[:, 1]]
    h1 = P[:, x0[:, 0], x1[:, 1]]
    h2 = P[:, x1[:, 0], x0[:, 1]]
    h3 = P[:, x1[:, 0], x1[:, 1]]
    hl = (1 - a[:, 0]) * h0 + a[:, 0] * h2
    hr = (1 - a[:, 0]) * h1 + a[:, 0] * h3
    return (1 - a[:, 1]) * hl + a[:, 1] * hr


def heights_sources(maps, placements, xp, cell, origins):
    """Every placement's heights under patch-frame points xp [n, 2]: [placements, n]."""
    src = placements[:, 0].astype(np.intp)[:, None]
    c = np.cos(placements[:, 3])[:, None]
    s = np.sin(placements[:, 3])[:, None]
    px = xp[None, :, 0]
    pz = xp[None, :, 1]
    x = placements[:, 1:2] + c * px + s * pz
    z = placements[:, 2:3] - s * px + c * pz
    return bilinear_maps(maps, np.broadcast_to(src, x.shape), x, z, cell, origins)


def score(lookup, contact, free, airborne, origin, contact_weight, k=10):
    cxz = contact[:, :2] - origin
    cy = contact[:, 2]
    hc = lookup(cxz)
    hc_mean = hc.mean(axis=1)
    cy_mean = cy.mean()
    terr = contact_weight * (((hc - hc_mean[:, None]) - (cy - cy_mean)[None]) ** 2).mean(axis=1)
    for pts in (free, airborne):
        if len(pts):
            h = lookup(pts[:, :2] - origin)
            terr = terr + (np.maximum((h - hc_mean[:, None]) - (pts[:, 2] - cy_mean)[None],
                                      0.0) ** 2).mean(axis=1)
    return np.argsort(terr)[:k]


def main(argv):
    args = argv[1:]
    if not args or args[0].startswith("-"):
        sys.stderr.write(__doc__)
        return 2
    dump = args[0]
    mode, reps, max_segments, contact_weight = "pfnn", 3, None, 1.0
    i = 1
    while i < len(args):
        if args[i] == "--mode":
            mode = args[i + 1]
            i += 2
        elif args[i] == "--reps":
            reps = int(args[i + 1])
            i += 2
        elif args[i] == "--segments":
            max_segments = int(args[i + 1])
            i += 2
        elif args[i] == "--pfnn-weights":
            contact_weight = 0.1
            i += 1
        else:
            sys.stderr.write(__doc__)
            return 2
    with open(os.path.join(dump, "meta.json")) as f:
        meta = json.load(f)
    maps = load(dump, "maps.npy")
    placements = load(dump, "placements.npy")
    cell = float(meta["cell_m"])
    origins = np.asarray(meta["map_origins"], dtype=np.float64)
    cells = int(meta["patch_cells"])

    if mode == "pfnn":
        # The patch array is cached, keyed by the bytes it is cut from.
        cache = os.path.join(dump, "patches.npy")
        key = hashlib.sha256(maps.tobytes() + placements.tobytes() +
                             str(cells).encode()).hexdigest()
        key_path = cache + ".key"
        if (os.path.exists(cache) and os.path.exists(key_path)
                and open(key_path).read() == key):
            P = np.load(cache)
        else:
            t0 = time.perf_counter()
            P = build_patches(maps, placements, cell, origins, cells)
            np.save(cache, P)
            with open(key_path, "w") as f:
                f.write(key)
            sys.stderr.write("numpy_pfnn_fit: built %s %s in %.1f s (not timed)\n"
                             % (cache, P.shape, time.perf_counter() - t0))
        lookup = lambda xp: patchfunc(P, xp, cell)  # noqa: E731
        impl = "numpy_pfnn"
    elif mode == "sources":
        lookup = lambda xp: heights_sources(maps, placements, xp, cell, origins)  # noqa: E731
        impl = "numpy_pfnn_sources"
    else:
        sys.stderr.write("numpy_pfnn_fit: unknown mode %s\n" % mode)
        return 2

    segments = meta["segments"][:max_segments] if max_segments else meta["segments"]
    for seg in segments:
        if seg["flat"]:
            continue
        s = seg["index"]
        contact = load(dump, "seg%02d_contact.npy" % s)
        free = load(dump, "seg%02d_free.npy" % s)
        airborne = load(dump, "seg%02d_airborne.npy" % s)
        origin = np.asarray(seg["origin_xz"], dtype=np.float64)
        wall, cpu = [], []
        for _ in range(reps):
            t0, c0 = time.perf_counter(), time.process_time()
            top = score(lookup, contact, free, airborne, origin, contact_weight)
            c1, t1 = time.process_time(), time.perf_counter()
            wall.append(t1 - t0)
            cpu.append(c1 - c0)
        print("fit\t%s\t%d\t%d\t0\t%d\t%.9f\t%.9f\t%s"
              % (impl, s, len(contact) + len(free) + len(airborne), reps,
                 float(np.median(wall)), float(np.median(cpu)),
                 ",".join(str(int(t)) for t in top)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
