#!/usr/bin/python3
"""Random single-row reads from a shard rewritten with other /X, /Y chunk shapes and chunk
cache sizes (issue 19: should random single-row access be a trap?). Measures h5py only.

Usage: bench_chunks.py SHARD.h5 [--rows N] [--reads R] [--chunks 182/845,190/850,32,8,1] [--tmp DIR]

Copies the first N rows (20000) of /X and /Y into DIR (/tmp) once per chunk height (rows per
chunk, "X/Y" for different heights of /X and /Y; uncompressed, as the shard). 182/845 are the
shard's own for the mcst layout (just under 1 MiB each); 190/850 just over 1 MiB, which HDF5
reads past its 1 MiB chunk cache. Then it reads R (3000) random rows, one h5py call for X and
one for Y per row as a map-style Dataset does, in one process, with the default chunk cache
(1 MiB), with rdcc_nbytes=0, and with a cache as large as the copy (rdcc_nbytes = its size,
rdcc_nslots a prime above 10x its chunk count). Prints rows/s. Warm page cache (the copy was
just written). The copies are deleted at exit.
"""
import argparse
import os
import tempfile
import time

import h5py
import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("shard")
    p.add_argument("--rows", type=int, default=20000)
    p.add_argument("--reads", type=int, default=3000)
    p.add_argument("--chunks", default="182/845,190/850,32,8,1")
    p.add_argument("--tmp", default="/tmp")
    args = p.parse_args()
    with h5py.File(args.shard, "r") as f:
        x, y = f["X"][:args.rows], f["Y"][:args.rows]
        print(f"{args.shard}: /X chunks {f['X'].chunks}, /Y chunks {f['Y'].chunks}; first {len(x)} rows, "
              f"{x.nbytes / 1e6:.0f} + {y.nbytes / 1e6:.0f} MB")
    picks = np.random.default_rng(1).integers(0, len(x), args.reads)
    with tempfile.TemporaryDirectory(dir=args.tmp) as tmp:
        for spec in args.chunks.split(","):
            rows, y_rows = (int(v) for v in (spec.split("/") + [spec])[:2])
            path = os.path.join(tmp, f"chunks{rows}.h5")
            with h5py.File(path, "w") as f:
                f.create_dataset("X", data=x, chunks=(rows, x.shape[1]))
                f.create_dataset("Y", data=y, chunks=(y_rows, y.shape[1]))
            chunk_kb = rows * x.shape[1] * 4 / 1024
            n_chunks = -(-len(x) // rows)
            size = x.nbytes + y.nbytes
            for name, opts in (("default 1 MiB cache", {}), ("rdcc_nbytes=0", {"rdcc_nbytes": 0}),
                               ("cache = whole copy", {"rdcc_nbytes": size, "rdcc_nslots": 10 * n_chunks + 1})):
                with h5py.File(path, "r", **opts) as f:
                    X, Y = f["X"], f["Y"]
                    t = time.perf_counter()
                    for i in picks:
                        X[i], Y[i]
                    rate = len(picks) / (time.perf_counter() - t)
                print(f"chunks of {spec:>7} rows ({chunk_kb:7.1f} KiB of /X), {name:<20} {rate:9.0f} rows/s", flush=True)
            os.remove(path)


if __name__ == "__main__":
    main()
