#!/usr/bin/python3
"""Reads a mocapforge dataset with h5py as a trainer would (docs/format.md) and checks it.

Usage: test_read_shards.py DATASET_DIR   (output.dir of a finished build; this builds nothing)

Runs the README's snippet, extracted from README.md's "Reading the shards from Python" section
as printed (its "out/demo" replaced by DATASET_DIR, so the README cannot drift from this test):
one epoch of its DataLoader (2 workers) must give every (X, Y) row pair of the training shards
exactly once, shuffled. Then checks: the shards' shapes against the manifest and the layout
JSON; that the layout slices X into its blocks and fine_past reshapes into (K, J*6) tokens;
that the normalised training columns have mean about 0 (|mean| < 1e-3 per column, per block)
and that each channel group's mean column std equals the block's weight (0.1 for the joint
blocks with the default [stats]). Exits non-zero with a message on the first failure. Needs
python3-torch (the snippet's DataLoader), python3-h5py and python3-numpy (Debian 12).
"""
import collections
import json
import os
import re
import sys

try:
    import tomllib  # Python >= 3.11 (Debian 12)
except ImportError:  # pragma: no cover
    tomllib = None

import h5py
import numpy as np

try:
    import torch
except ImportError:
    print("test_read_shards: FAILED: PyTorch is missing (apt-get install python3-torch; run.sh installs it)",
          file=sys.stderr)
    sys.exit(1)



class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def snippet_text():
    """The python block of README.md's "Reading the shards from Python" section, as printed."""
    readme = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "README.md")
    text = open(readme, encoding="utf-8").read()
    section = text[text.index("### Reading the shards from Python"):]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    check(match is not None, "README.md: no python block under 'Reading the shards from Python'")
    return match.group(1)


def run_snippet(root):
    """Runs the snippet with its dataset directory "out/demo" replaced by root; its names."""
    text = snippet_text()
    check('"out/demo"' in text, 'the README snippet does not read "out/demo"')
    namespace = {"__name__": "readme_snippet"}
    exec(compile(text.replace('"out/demo"', repr(root)), "README.md", "exec"), namespace)
    for name in ("MocapShards", "loader", "xb", "yb"):
        check(name in namespace, f"the README snippet defines no {name}")
    return namespace


def check_epoch(loader, x_all, y_all):
    """One epoch of the snippet's loader: every (x, y) row pair once, not in storage order."""
    want = collections.Counter(x.tobytes() + y.tobytes() for x, y in zip(x_all, y_all))
    got, first = collections.Counter(), None
    for x, y in loader:
        check(x.dtype == torch.float32 and x.shape[0] == y.shape[0] and x.shape[1:] == x_all.shape[1:],
              f"an item is {x.dtype} {tuple(x.shape)}, {tuple(y.shape)}")
        x, y = x.numpy(), y.numpy()
        first = x if first is None else first
        got.update(a.tobytes() + b.tobytes() for a, b in zip(x, y))
    check(got == want, f"one epoch gave {sum(got.values())} rows ({len(got - want)} not in the shards), "
          f"expected each of the {len(x_all)} rows once")
    check(not np.array_equal(first[:16], x_all[:16]), "the first rows of the epoch are the first rows of the shards")


def weights_from_config(config_text):
    """joint_weight, other_weight and per-block weights of the effective config (stats.*)."""
    joint, other, per_block = 0.1, 1.0, {}
    if tomllib is not None and config_text:
        stats = tomllib.loads(config_text).get("stats", {})
        joint = float(stats.get("joint_weight", joint))
        other = float(stats.get("other_weight", other))
        for name, override in stats.get("blocks", {}).items():  # [stats.blocks.<name>]
            if "weight" in override:
                per_block[name] = float(override["weight"])
    return joint, other, per_block


def main(root):
    manifest = json.load(open(f"{root}/manifest.json"))
    check(manifest.get("format") == "mocapforge-dataset", "manifest format is not mocapforge-dataset")
    check(manifest.get("format_version") == 1, "manifest format_version is not 1")
    x_dim, y_dim = manifest["layout"]["x_dim"], manifest["layout"]["y_dim"]

    snippet = run_snippet(root)  # runs one epoch as printed (the loop over mini-batches)
    ds = snippet["MocapShards"](root, "train")
    rows = sum(b - a for _, a, b in ds.blocks)
    check(rows == manifest["totals"]["train_rows"],
          f"the dataset's chunks hold {rows} rows, the manifest {manifest['totals']['train_rows']} training rows")
    check(rows > 0, "no training rows")
    xs_all = np.concatenate([h5py.File(p, "r")["X"][:] for p in ds.paths])
    ys_all = np.concatenate([h5py.File(p, "r")["Y"][:] for p in ds.paths])
    check_epoch(snippet["loader"], xs_all, ys_all)
    check(tuple(snippet["xb"].shape[1:]) == (x_dim,) and 0 < snippet["xb"].shape[0] <= 256,
          f"the snippet's last mini-batch is {tuple(snippet['xb'].shape)}")

    # Shapes and attributes of every shard.
    for entry in manifest["shards"]:
        with h5py.File(f"{root}/{entry['name']}", "r") as f:
            n = entry["rows"]
            check(f.attrs["format"] == "mocapforge-shard", f"{entry['name']}: format attribute")
            check(int(np.asarray(f.attrs["format_version"]).ravel()[0]) == 1, f"{entry['name']}: format_version")
            for a in ("layout", "clips", "config", "version"):
                check(a in f.attrs, f"{entry['name']}: attribute {a} missing")
            layout = json.loads(f.attrs["layout"])
            check(f["X"].shape == (n, x_dim) and f["X"].dtype == np.float32, f"{entry['name']}: X is {f['X'].shape} {f['X'].dtype}")
            check(f["Y"].shape == (n, y_dim) and f["Y"].dtype == np.float32, f"{entry['name']}: Y is {f['Y'].shape} {f['Y'].dtype}")
            check(("P" in f) == layout["has_phase"], f"{entry['name']}: /P present = {'P' in f}, has_phase = {layout['has_phase']}")
            for name, dtype in (("clip", np.uint32), ("frame", np.uint32), ("mirrored", np.uint8),
                                ("gait", np.uint8), ("terrain", np.uint16)):
                check(f[name].shape == (n,) and f[name].dtype == dtype, f"{entry['name']}: {name} is {f[name].shape} {f[name].dtype}")
            for name, dim in (("X_mean", x_dim), ("X_std", x_dim), ("Y_mean", y_dim), ("Y_std", y_dim)):
                check(f["norm"][name].shape == (dim,), f"{entry['name']}: norm/{name} is {f['norm'][name].shape}")
            clips = json.loads(f.attrs["clips"])
            check(int(np.max(f["clip"][:])) < len(clips), f"{entry['name']}: a clip index is outside the clips table")

    with h5py.File(ds.paths[0], "r") as f:
        layout = json.loads(f.attrs["layout"])
        config_text = f.attrs["config"]
        zero_x = set(h5py.File(f"{root}/{manifest['stats']['name']}", "r")["X/zero_std_columns"][:].tolist())
        zero_y = set(h5py.File(f"{root}/{manifest['stats']['name']}", "r")["Y/zero_std_columns"][:].tolist())
    joint_w, other_w, block_w = weights_from_config(config_text)

    # The layout slices X and Y into contiguous blocks that cover every column.
    for side, dim in (("x", x_dim), ("y", y_dim)):
        stop = 0
        for b in layout[side]:
            check(b["start"] == stop, f"block {b['name']} starts at {b['start']}, expected {stop}")
            check(int(np.prod(b["shape"])) == b["stop"] - b["start"], f"block {b['name']}: shape {b['shape']} vs width")
            stop = b["stop"]
        check(stop == dim, f"the {side} blocks cover {stop} columns of {dim}")

    # The last row through the snippet's class; fine_past as (K, J*6) tokens.
    x, y = (part[-1] for part in ds[len(ds) - 1])
    check(np.array_equal(x, xs_all[-1]) and np.array_equal(y, ys_all[-1]), "the last chunk's last row differs from h5py")
    check(x.shape == (x_dim,) and y.shape == (y_dim,), f"a row is {x.shape}, {y.shape}")
    fine = next((b for b in layout["x"] if b["name"] == "fine_past"), None)
    if fine is not None:  # mcst; pfnn has no past-frame tokens
        k, j, c = fine["shape"]
        check(c == 6, f"fine_past has {c} channels per joint, expected 6")
        tokens = x[fine["start"]:fine["stop"]].reshape(fine["shape"][0], -1)
        check(tokens.shape == (k, j * 6), f"fine_past tokens are {tokens.shape}, expected {(k, j * 6)}")
        check(np.array_equal(tokens[1], x[fine["start"] + j * 6:fine["start"] + 2 * j * 6]),
              "token 1 is not the second past frame")
        check(np.array_equal(tokens.reshape(k, j, 6)[0, 2], x[fine["start"] + 12:fine["start"] + 18]),
              "token 0, joint 2 is not columns 12..17")
    else:
        check(layout["name"] != "mcst", "an mcst layout without a fine_past block")

    # Normalised training columns: mean ~ 0; each channel group's mean column std = w.
    xs, ys = xs_all.astype(np.float64), ys_all.astype(np.float64)
    report = []
    for side, values, zero in (("x", xs, zero_x), ("y", ys, zero_y)):
        mean, std = values.mean(axis=0), values.std(axis=0)
        for b in layout[side]:
            cols = np.arange(b["start"], b["stop"])
            worst = float(np.max(np.abs(mean[cols])))
            check(worst < 1e-3, f"block {b['name']}: a normalised training column has mean {worst:.3g}")
            w = block_w.get(b["name"], joint_w if b["norm"] == "joint" else other_w)
            last = b["shape"][-1]
            groups = b["channel_groups"] or [list(range(last))]
            for g in groups:
                gcols = [int(col) for col in cols if (col - b["start"]) % last in g and int(col) not in zero]
                if not gcols:
                    continue  # a constant group: std 1 / w, values 0
                block_std = float(np.mean(std[gcols]))
                check(abs(block_std - w) < 1e-3 * w,
                      f"block {b['name']} channels {g}: mean column std {block_std:.6g}, expected the weight {w:g}")
            report.append(f"{side}.{b['name']:<22} {str(b['shape']):<12} w={w:<4g} |mean|<{worst:.1e} "
                          f"pooled std {float(values[:, cols].std()):.4f}")

    print(f"{root}: {len(manifest['shards'])} shards, {len(ds)} training rows, x_dim {x_dim}, y_dim {y_dim}")
    print("\n".join(report))
    print("README snippet: one epoch, every row once, shuffled")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: test_read_shards.py DATASET_DIR", file=sys.stderr)
        sys.exit(2)
    try:
        sys.exit(main(sys.argv[1]))
    except Failure as e:
        print(f"test_read_shards: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
