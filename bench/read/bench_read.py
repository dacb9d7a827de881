#!/usr/bin/python3
"""Rows/s of the ways to read a mocapforge dataset from Python (issue 19): the README's snippet
(extracted from README.md, run as printed: 2 workers), examples/mcst_dataset.py's loader with
0, 1 and 2 workers, and raw h5py reads of the same shards (a new array per read, and
read_direct into one reused buffer: the floor); also the README snippet before
issue 19 (shuffled single rows), with a small row budget since it is slow.

Usage: bench_read.py DATASET_DIR [--rows N] [--repeat R] [--batch B] [--only NAME,...]

Every figure: rows of shuffled mini-batches of B rows (256) delivered to the training loop
per wall-clock second, after the first batch (worker start-up excluded), over N rows (40000);
and the CPU seconds spent per 10k rows by the main process plus its workers (from
/proc/PID/stat), which does not depend on how busy the machine is. The shards should be in
the page cache (read them once, e.g. with `cat DIR/*.h5 >/dev/null`): this measures the
reading code, not the disk. Runs each measurement R times (2) and prints every run.
"""
import argparse
import os
import re
import sys
import time

import h5py
import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "examples"))
from mcst_dataset import MocapShards, make_loader, batches  # noqa: E402


def readme_snippet():
    """The python block of README.md's "Reading the shards from Python" section."""
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    section = text[text.index("### Reading the shards from Python"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def children():
    """Process ids of this process's children (the DataLoader workers)."""
    pids = []
    for task in os.listdir(f"/proc/{os.getpid()}/task"):
        pids += [int(p) for p in open(f"/proc/{os.getpid()}/task/{task}/children").read().split()]
    return pids


def cpu_seconds(pids):
    total = 0.0
    for pid in pids:
        try:
            fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except FileNotFoundError:
            pass
    return total


def measure(name, make_batches, rows):
    """Wall-clock rows/s and CPU s per 10k rows of the batches, after the first one."""
    it = make_batches()
    next(it)
    pids = [os.getpid()] + children()
    main0, cpu0, t0, n = cpu_seconds(pids[:1]), cpu_seconds(pids), time.perf_counter(), 0
    for batch in it:
        n += batch[0].shape[0]
        if n >= rows:
            break
    wall, cpu, main = time.perf_counter() - t0, cpu_seconds(pids) - cpu0, cpu_seconds(pids[:1]) - main0
    print(f"{name:<34} {n / wall:9.0f} rows/s   {cpu / n * 1e4:6.2f} CPU s per 10k rows "
          f"(main process {main / n * 1e4:4.2f})   {n} rows, {wall:.1f} s", flush=True)
    return n / wall


def readme(root, batch):
    """The README snippet as printed; its loader's items cut into batches as its comment says."""
    namespace = {}
    exec(compile(readme_snippet().replace('"out/demo"', repr(root)), "README.md", "exec"), namespace)
    loader = namespace["loader"]

    def make():
        for x, y in loader:
            for i in range(0, len(x), batch):
                yield x[i:i + batch], y[i:i + batch]
    return make


class SingleRows:
    """The README snippet before issue 19: a map-style Dataset of single rows."""

    def __init__(self, root):
        ds = MocapShards(root)
        self.paths, self.starts, self.files, self.pid = ds.paths, ds.starts, None, None

    def __len__(self):
        return int(self.starts[-1])

    def __getitem__(self, i):
        if self.pid != os.getpid():
            self.files, self.pid = [h5py.File(p, "r") for p in self.paths], os.getpid()
        k = int(np.searchsorted(self.starts, i, side="right")) - 1
        return self.files[k]["X"][i - self.starts[k]], self.files[k]["Y"][i - self.starts[k]]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("dataset")
    p.add_argument("--rows", type=int, default=40000)
    p.add_argument("--single-rows", type=int, default=1500, help="row budget of the slow single-row reader")
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--batch", type=int, default=256)
    p.add_argument("--only", default="", help="comma-separated names: h5py, h5py-reuse, readme, loader-0, loader-1, loader-2, single-rows")
    args = p.parse_args()
    torch.set_num_threads(1)
    only = set(filter(None, args.only.split(",")))
    ds = MocapShards(args.dataset)
    x_mb = ds.x_dim * 4 * len(ds) / 1e6
    print(f"{args.dataset}: {len(ds)} training rows, x_dim {ds.x_dim}, y_dim {ds.y_dim}, /X {x_mb:.0f} MB, "
          f"chunks of {ds.chunk_rows()} rows; {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f}")

    def raw_h5py(reuse):  # chunk blocks in a random order, one hyperslab each, no DataLoader
        files = [h5py.File(path, "r") for path in ds.paths]
        blocks = ds.blocks()
        x = np.empty((max(ds.chunk_rows()), ds.x_dim), np.float32)
        y = np.empty((max(ds.chunk_rows()), ds.y_dim), np.float32)
        for b in np.random.default_rng(1).permutation(len(blocks)):
            a, z = blocks[b]
            k = int(np.searchsorted(ds.starts, a, side="right")) - 1
            lo, hi = a - int(ds.starts[k]), z - int(ds.starts[k])
            if not reuse:  # a new array per read, as f["X"][a:b] gives
                yield files[k]["X"][lo:hi], files[k]["Y"][lo:hi]
                continue
            files[k]["X"].read_direct(x, np.s_[lo:hi], np.s_[:hi - lo])
            files[k]["Y"].read_direct(y, np.s_[lo:hi], np.s_[:hi - lo])
            yield x[:hi - lo], y[:hi - lo]

    def example(workers):
        loader = make_loader(MocapShards(args.dataset), seed=1, workers=workers)
        return lambda: batches(loader, args.batch)

    def single_rows():
        loader = torch.utils.data.DataLoader(SingleRows(args.dataset), batch_size=args.batch, shuffle=True,
                                             num_workers=2)
        return lambda: iter(loader)

    cases = [("h5py", "raw h5py, chunk blocks", lambda: (lambda: raw_h5py(False))),
             ("h5py-reuse", "raw h5py, read_direct, one buffer", lambda: (lambda: raw_h5py(True))),
             ("readme", "README snippet (2 workers)", lambda: readme(args.dataset, args.batch))]
    cases += [(f"loader-{w}", f"mcst_dataset loader, {w} workers", (lambda w=w: example(w))) for w in (0, 1, 2)]
    cases += [("single-rows", "single rows (README before), 2 w.", single_rows)]
    for repeat in range(args.repeat):
        print(f"-- run {repeat + 1}, load average {os.getloadavg()[0]:.1f}")
        for key, name, setup in cases:
            if only and key not in only:
                continue
            measure(name, setup(), args.single_rows if key == "single-rows" else args.rows)


if __name__ == "__main__":
    main()
