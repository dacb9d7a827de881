#!/usr/bin/python3
"""numpy's loadtxt of a BVH file's MOTION block: the peer of mocapforge_bvh.cc in run.sh.

    /usr/bin/python3 numpy_bvh.py [--min-reps N] [--min-time S] FILE.bvh...

Each file is read into memory (a str) once. Each parse finds the line after 'Frame Time:',
wraps the rest in io.StringIO (both outside the clock, about 4 % of the total on 01_01.bvh)
and times np.loadtxt on it (float64, white space separated). The hierarchy is not parsed at
all and only loadtxt is timed, both in numpy's favour. Prints the same tab-separated line as
the C++ programs: parse <impl> <file> <bytes> <frames> <reps> <median wall s> <median cpu s>
(time.perf_counter and time.process_time, the process's CPU time).
"""
import io
import sys
import time

import numpy as np


def motion_block(text):
    at = text.index("Frame Time:")
    start = text.index("\n", at) + 1
    return io.StringIO(text[start:])


def main(argv):
    min_reps, min_time, files = 10, 1.0, []
    i = 1
    while i < len(argv):
        if argv[i] == "--min-reps":
            min_reps = int(argv[i + 1])
            i += 2
        elif argv[i] == "--min-time":
            min_time = float(argv[i + 1])
            i += 2
        else:
            files.append(argv[i])
            i += 1
    if not files:
        sys.stderr.write(__doc__)
        return 2
    for path in files:
        with open(path, "rb") as f:
            raw = f.read()
        text = raw.decode("utf-8")
        np.loadtxt(motion_block(text))  # warm-up
        wall, cpu = [], []
        while len(wall) < min_reps or sum(wall) < min_time:
            block = motion_block(text)
            t0, c0 = time.perf_counter(), time.process_time()
            motion = np.loadtxt(block)
            c1, t1 = time.process_time(), time.perf_counter()
            wall.append(t1 - t0)
            cpu.append(c1 - c0)
        print("parse\tnumpy_loadtxt\t%s\t%d\t%d\t%d\t%.9f\t%.9f"
              % (path, len(raw), motion.shape[0], len(wall), float(np.median(wall)),
                 float(np.median(cpu))), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
