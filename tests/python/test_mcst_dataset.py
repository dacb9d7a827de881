#!/usr/bin/python3
"""Checks examples/mcst_dataset.py (the PyTorch Dataset over the shards) against h5py reads.

Usage: test_mcst_dataset.py DATASET_DIR   (output.dir of a finished build; this builds nothing)

For each split of the dataset: the chunk blocks tile the rows, lie inside one shard and are
aligned to the shards' /X chunks; the sampler's order is a seeded permutation (same seed and
epoch -> same order); one epoch through a DataLoader (in-process, 2 forked workers, 2 spawned
workers, which pickles the dataset) yields every row exactly once, equal to h5py's direct read
of it, as float32 tensors, without the main process ever opening a shard (with the workers'
reused buffers and without); an item is the shuffled rows of whole chunk blocks; batches()
keeps X, Y and the row numbers together and yields every row once per epoch; SequenceSampler
windows are consecutive frames of one clip, mirrored flag and terrain variant. Needs
python3-torch (fails, does not skip, without it: run.sh installs it), python3-h5py,
python3-numpy. Exits non-zero with a message on the first failure.
"""
import json
import os
import sys

import h5py
import numpy as np

try:
    import torch
except ImportError:
    print("test_mcst_dataset: FAILED: PyTorch is missing (apt-get install python3-torch; run.sh installs it)",
          file=sys.stderr)
    sys.exit(1)

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples"))
from mcst_dataset import ChunkBlockSampler, MocapShards, SequenceSampler, batches, make_loader  # noqa: E402


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def direct_read(root, split):
    """X, Y of the split, shard after shard in manifest order, read with h5py alone."""
    manifest = json.load(open(os.path.join(root, "manifest.json")))
    xs, ys, chunks = [], [], []
    for s in manifest["shards"]:
        if s["split"] == split:
            with h5py.File(os.path.join(root, s["name"]), "r") as f:
                xs.append(f["X"][:])
                ys.append(f["Y"][:])
                chunks.append(f["X"].chunks)
    if not xs:
        return np.zeros((0, manifest["layout"]["x_dim"]), np.float32), np.zeros((0, manifest["layout"]["y_dim"]), np.float32), []
    return np.concatenate(xs), np.concatenate(ys), chunks


def check_epoch(name, ds, loader, x_all, y_all, in_workers):
    """One epoch of `loader` (whole blocks, sampler order): every row once, equal to h5py.
    With in_workers, the main process must not have opened a shard."""
    order = [r for block in loader.sampler for r in block]
    check(sorted(order) == list(range(len(ds))), f"{name}: the sampler's blocks do not cover every row exactly once")
    got_x, got_y, got_rows = [], [], []
    for x, y, rows in loader:
        check(isinstance(x, torch.Tensor) and x.dtype == torch.float32 and y.dtype == torch.float32,
              f"{name}: a block is not float32 tensors ({type(x)}, {getattr(x, 'dtype', None)})")
        check(x.shape[0] == y.shape[0] == rows.shape[0], f"{name}: block shapes {x.shape}, {y.shape}, {rows.shape}")
        got_x.append(x.numpy().copy())  # kept past the next items: copied (reused worker buffers)
        got_y.append(y.numpy().copy())
        got_rows.append(rows.numpy())
    rows = np.concatenate(got_rows) if got_rows else np.zeros(0, np.int64)
    check(rows.tolist() == order, f"{name}: the loader's blocks are not in the sampler's order")
    if len(ds):
        check(np.array_equal(np.concatenate(got_x), x_all[rows]), f"{name}: X differs from h5py's read")
        check(np.array_equal(np.concatenate(got_y), y_all[rows]), f"{name}: Y differs from h5py's read")
    if in_workers:
        check(ds._files is None, f"{name}: the main process opened the shards (they must be opened per worker)")


def check_split(root, split):
    x_all, y_all, chunks = direct_read(root, split)
    ds = MocapShards(root, split=split, return_index=True)
    check(ds._files is None, "the Dataset opened shards in __init__")
    check(len(ds) == x_all.shape[0], f"{split}: {len(ds)} rows, h5py reads {x_all.shape[0]}")
    print(f"{split}: {len(ds)} rows in {len(ds.paths)} shard(s), /X chunks {chunks}")
    if len(ds) == 0:  # e.g. the demo (a single capture has no validation split)
        check(ds.blocks() == [] and list(make_loader(ds)) == [], f"{split}: an empty split yields blocks")
        print(f"{split}: no rows, the loader yields nothing")
        return

    # Blocks: tile [0, N), each inside one shard, starting on a chunk boundary, at most a chunk.
    blocks = ds.blocks()
    check(ds._files is None, f"{split}: reading the chunk layout left a handle open")
    stop = 0
    for a, b in blocks:
        check(a == stop and b > a, f"{split}: block [{a}, {b}) does not follow {stop}")
        k = int(np.searchsorted(ds.starts, a, side="right")) - 1
        local, chunk = a - int(ds.starts[k]), ds.chunk_rows()[k]
        check(b <= ds.starts[k + 1], f"{split}: block [{a}, {b}) crosses the end of shard {k}")
        check(local % chunk == 0 and b - a <= chunk, f"{split}: block [{a}, {b}) is not aligned to chunks of {chunk}")
        if chunks[k]:
            check(chunk == chunks[k][0], f"{split}: chunk rows {chunk}, /X chunks {chunks[k]}")
        stop = b
    check(stop == len(ds), f"{split}: the blocks end at {stop}, not {len(ds)}")

    # Sampler order: a deterministic permutation of the blocks.
    s1, s2 = ChunkBlockSampler(ds, seed=7), ChunkBlockSampler(ds, seed=7)
    check(s1.order() == s2.order(), f"{split}: the same seed gave two block orders")
    check(sorted(s1.order()) == list(range(len(blocks))), f"{split}: the block order is not a permutation")
    if len(blocks) > 2:
        orders = []
        for epoch in range(4):
            s1.set_epoch(epoch)
            orders.append(tuple(s1.order()))
        check(len(set(orders)) > 1, f"{split}: set_epoch does not change the block order")

    # Single rows, slices and scattered rows against h5py.
    for i in (0, len(ds) - 1, len(ds) // 2):
        x, y, r = ds[i]
        check(np.array_equal(x.numpy(), x_all[i]) and np.array_equal(y.numpy(), y_all[i]) and int(r) == i,
              f"{split}: row {i} differs from h5py's read")
    pick = np.array([len(ds) - 1, 0, len(ds) // 3, len(ds) // 3])
    x, y, r = ds[pick.tolist()]
    check(np.array_equal(x.numpy(), x_all[pick]) and np.array_equal(r.numpy(), pick),
          f"{split}: rows {pick.tolist()} differ from h5py's read")
    a, z = len(ds) // 4, len(ds) // 4 + 10
    x, y, r = ds[a:z]
    check(np.array_equal(x.numpy(), x_all[a:z]) and np.array_equal(y.numpy(), y_all[a:z]),
          f"{split}: rows {a}:{z} differ from h5py's read")
    ds.close()

    # Items: the rows of `group` whole chunk blocks, shuffled (every row of a block in one item).
    sampler = ChunkBlockSampler(ds, seed=3, group=2)
    block_of = np.zeros(len(ds), np.int64)
    for n, (a, b) in enumerate(blocks):
        block_of[a:b] = n
    for item in sampler:
        got = set(block_of[item].tolist())
        check(len(got) <= 2 and sum(blocks[n][1] - blocks[n][0] for n in got) == item.size,
              f"{split}: an item of group 2 is not the rows of two whole blocks")
    if len(blocks) > 1:
        item = next(iter(sampler))
        check(not np.array_equal(item, np.sort(item)), f"{split}: the rows of an item are in row order")

    # One epoch per loader kind; lazily opened handles in the workers only.
    for name, workers, context, reuse in (("in-process", 0, None, True), ("2 forked workers", 2, "fork", True),
                                          ("2 spawned workers", 2, "spawn", True),
                                          ("2 forked workers, new buffers", 2, "fork", False)):
        ds_run = MocapShards(root, split=split, return_index=True)
        loader = make_loader(ds_run, seed=3, workers=workers, multiprocessing_context=context, reuse_buffers=reuse)
        for epoch in (0, 1):
            loader.sampler.set_epoch(epoch)
            check_epoch(f"{split}, {name}, epoch {epoch}", ds_run, loader, x_all, y_all, in_workers=workers > 0)
        if not reuse:  # without reuse, items may be kept as they are
            kept = list(loader)
            check(all(np.array_equal(x.numpy(), x_all[r.numpy()]) for x, _, r in kept),
                  f"{split}, {name}: kept items changed")
        del loader

    # Mini-batches: x, y and row numbers stay together; every row once per epoch.
    ds_run = MocapShards(root, split=split, return_index=True)
    loader = make_loader(ds_run, seed=3, workers=2)
    for epoch in (0, 1):
        loader.sampler.set_epoch(epoch)
        seen = []
        for x, y, rows in batches(loader, batch_size=64, drop_last=False):
            check(x.shape[0] <= 64, f"{split}: a batch of {x.shape[0]} rows")
            r = rows.numpy()
            check(np.array_equal(x.numpy(), x_all[r]) and np.array_equal(y.numpy(), y_all[r]),
                  f"{split}: a batch's X or Y rows do not match its row numbers")
            seen.extend(r.tolist())
        check(sorted(seen) == list(range(len(ds_run))), f"{split}, epoch {epoch}: the batches do not yield every row once")
        if len(seen) > 1:
            check(seen != sorted(seen), f"{split}: the batches are in row order")
        kept = sum(b[0].shape[0] for b in batches(loader, 64, drop_last=True))
        check(kept == len(ds_run) - len(ds_run) % 64 or len(ds_run) < 64,
              f"{split}: drop_last kept {kept} of {len(ds_run)} rows")
    check_sequences(root, split, x_all)
    print(f"{split}: every row once per epoch, equal to h5py (in-process, forked and spawned workers)")


def check_sequences(root, split, x_all):
    """SequenceSampler: windows of consecutive frames of one clip, mirrored flag and variant,
    as many as the runs hold, read equal to h5py (2 workers)."""
    ds = MocapShards(root, split=split, return_index=True)
    source, clip, mirrored, terrain, frame = ds.row_keys()
    length, batch = 16, 4
    sampler = SequenceSampler(ds, length, batch, seed=5)
    w = sampler.windows
    check(w.shape[1:] == (length,), f"{split}: windows of shape {w.shape}")
    if len(w):
        for key, name in ((clip, "clip"), (mirrored, "mirrored"), (terrain, "terrain")):
            check(bool(np.all(key[w] == key[w[:, :1]])), f"{split}: a window mixes values of /{name}")
        check(bool(np.all(np.diff(frame[w], axis=1) == 1)), f"{split}: a window's frames are not consecutive")
        check(len(np.unique(w)) == w.size, f"{split}: windows overlap with the default stride")
    # Expected count: per (clip, mirrored, terrain) run of consecutive frames, floor(len / length).
    expected, runs = 0, 0
    for c, m, t in set(zip(clip.tolist(), mirrored.tolist(), terrain.tolist())):
        f = np.sort(frame[(clip == c) & (mirrored == m) & (terrain == t)])
        for run in np.split(f, np.nonzero(np.diff(f) != 1)[0] + 1):
            expected += run.size // length
            runs += 1
    check(len(w) == expected and sampler.runs == runs,
          f"{split}: {len(w)} windows in {sampler.runs} runs, expected {expected} in {runs}")
    check(len(sampler) == len(w) // batch, f"{split}: {len(sampler)} batches of {batch} from {len(w)} windows")
    seen = []
    for x, y, rows in make_loader(ds, workers=2, sampler=sampler):
        r = rows.numpy()
        check(x.shape[0] == batch * length and np.array_equal(x.numpy(), x_all[r]),
              f"{split}: a sequence batch differs from h5py's read")
        seen.extend(r.reshape(batch, length)[:, 0].tolist())
    check(len(seen) == len(sampler) * batch and set(seen) <= set(w[:, 0].tolist()),
          f"{split}: the sequence batches do not start at the sampler's windows")
    print(f"{split}: {len(w)} sequences of {length} frames in {runs} runs, read equal to h5py")


def main(root):
    torch.set_num_threads(1)
    manifest = json.load(open(os.path.join(root, "manifest.json")))
    check(manifest["totals"]["train_rows"] > 0, "no training rows")
    for split in ("train", "val"):
        check_split(root, split)
    # A dataset directory without a manifest is not complete (docs/format.md): a clear error.
    try:
        MocapShards(os.path.join(root, "no-such-dir"))
        raise Failure("a directory without manifest.json was accepted")
    except FileNotFoundError:
        pass
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: test_mcst_dataset.py DATASET_DIR", file=sys.stderr)
        sys.exit(2)
    try:
        sys.exit(main(sys.argv[1]))
    except Failure as e:
        print(f"test_mcst_dataset: FAILED: {e}", file=sys.stderr)
        sys.exit(1)
