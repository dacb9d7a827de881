#!/usr/bin/python3
"""Prints run.sh's table of ratios from the raw results in OUT_DIR (Markdown).

    /usr/bin/python3 summarize.py OUT_DIR

Reads OUT_DIR/parse.tsv, fit.tsv, build.tsv, machine.txt and load.tsv (any missing part is
left out). Every figure is a median: per file or segment the median over rounds of each
run's own median; ratios are peer time / mocapforge time of those medians, on CPU time (the
comparisons are single-threaded, and on a shared machine wall time also counts the time a
process waited for a core) with the wall-time ratio beside it.
"""
import collections
import os
import statistics
import sys


def rows(path):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [line.rstrip("\n").split("\t") for line in f if line.strip()]


def med(values):
    return statistics.median(values) if values else float("nan")


def fmt(x, digits=1):
    if x != x:
        return "-"
    return f"{x:,.{digits}f}"


def parse_table(out):
    data = collections.defaultdict(lambda: ([], []))  # (impl, file) -> ([wall], [cpu]) per round
    meta = {}
    for r in rows(os.path.join(out, "parse.tsv")):
        if r[0] != "parse":
            continue
        impl, path, size, frames = r[1], r[2], int(r[3]), int(r[4])
        data[(impl, path)][0].append(float(r[6]))
        data[(impl, path)][1].append(float(r[7]))
        meta.setdefault(path, (size, frames))
    if not data:
        return []
    files = list(meta)
    for r in rows(os.path.join(out, "parse.tsv")):
        if r[0] == "parse" and int(r[4]) != meta[r[2]][1]:
            sys.stderr.write(f"summarize: {r[1]} read {r[4]} frames of {r[2]}, "
                             f"not {meta[r[2]][1]}\n")
    wall = {k: med(v[0]) for k, v in data.items()}
    cpu = {k: med(v[1]) for k, v in data.items()}
    nan = float("nan")
    lines = [
        "| file | size | frames | mocapforge MB/s | mocapforge frames/s | Assimp MB/s | "
        "loadtxt MB/s | x Assimp (wall) | x loadtxt (wall) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]

    def row(name, size, frames, t, w):
        m, a, n = t["mocapforge"], t["assimp"], t["numpy_loadtxt"]
        bold = "**" if name.startswith("all") else ""
        return (f"| {name} | {size / 1e6:.2f} MB | {frames:,} | {fmt(size / m / 1e6, 0)} | "
                f"{fmt(frames / m / 1e3, 0)} k | {fmt(size / a / 1e6, 1)} | "
                f"{fmt(size / n / 1e6, 1)} | {bold}{fmt(a / m)}{bold} "
                f"({fmt(w['assimp'] / w['mocapforge'])}) | {bold}{fmt(n / m)}{bold} "
                f"({fmt(w['numpy_loadtxt'] / w['mocapforge'])}) |")

    impls = ["mocapforge", "mocapforge_reused", "assimp", "numpy_loadtxt"]
    tot_c = collections.defaultdict(float)
    tot_w = collections.defaultdict(float)
    for path in files:
        size, frames = meta[path]
        t = {i: cpu.get((i, path), nan) for i in impls}
        w = {i: wall.get((i, path), nan) for i in impls}
        for i in impls:
            tot_c[i] += t[i]
            tot_w[i] += w[i]
        lines.append(row("`" + "/".join(path.split("/")[-2:]) + "`", size, frames, t, w))
    size = sum(meta[p][0] for p in files)
    frames = sum(meta[p][1] for p in files)
    lines.append(row(f"all {len(files)} files", size, frames, tot_c, tot_w))
    rounds = max(len(v[0]) for v in data.values())
    r = tot_c["mocapforge_reused"]
    lines.append("")
    lines.append(
        f"MB/s = 10^6 bytes of the whole file per CPU second; medians of {rounds} rounds, each "
        f"the median of >= 10 parses and >= 1 s. Ratios = peer time / mocapforge time, CPU "
        f"time (wall time in brackets). mocapforge parses into a fresh `BvhFile` each time (as "
        f"Assimp builds a fresh scene); reusing one `BvhFile` (BM_ParseBvh's way): "
        f"{fmt(size / r / 1e6, 0)} MB/s over all files, {fmt(tot_c['assimp'] / r)}x Assimp, "
        f"{fmt(tot_c['numpy_loadtxt'] / r)}x loadtxt.")
    return lines


def fit_table(out):
    data = collections.defaultdict(lambda: ([], []))  # (impl, seg) -> ([wall], [cpu])
    top = {}
    flat = set()
    points = {}
    for r in rows(os.path.join(out, "fit.tsv")):
        if r[0] != "fit":
            continue
        impl, seg = r[1], int(r[2])
        points[seg] = int(r[3])
        if r[4] == "1":
            flat.add(seg)
            continue
        data[(impl, seg)][0].append(float(r[6]))
        data[(impl, seg)][1].append(float(r[7]))
        top[(impl, seg)] = r[8].split(",")
    if not data:
        return []
    segs = sorted({s for (_, s) in data})
    wall = {k: med(v[0]) for k, v in data.items()}
    cpu = {k: med(v[1]) for k, v in data.items()}
    base = "mocapforge"
    impls = [("mocapforge", "mocapforge `FitSegment`, coarse to fine (default), 1 thread"),
             ("mocapforge_exhaustive", "mocapforge `FitSegment`, exhaustive, 1 thread"),
             ("numpy_pfnn", "numpy, PFNN's way: pre-cut patch array [20000][129][129]"),
             ("numpy_pfnn_sources", "numpy, placements applied to the points, source maps"),
             ("cpp_bilinear_exhaustive", "reference: C++ `Heightmap::At` (bilinear, no rays), "
              "exhaustive, 1 thread")]
    lines = ["| implementation | CPU time per segment | time / mocapforge time, CPU: median (min-max) | "
             "wall time per segment | time / mocapforge time, wall | top 10 = exhaustive top 10 |",
             "| --- | ---: | --- | ---: | ---: | --- |"]
    for impl, label in impls:
        have = [s for s in segs if (impl, s) in cpu and (base, s) in cpu]
        if not have:
            continue
        rc = [cpu[(impl, s)] / cpu[(base, s)] for s in have]
        rw = [wall[(impl, s)] / wall[(base, s)] for s in have]
        overlaps = []
        for s in have:
            ref = top.get(("mocapforge_exhaustive", s))
            mine = top.get((impl, s))
            if ref and mine:
                overlaps.append(len(set(ref) & set(mine)))
        agree = (f"{sum(o == 10 for o in overlaps)}/{len(overlaps)} segments; median "
                 f"{med(overlaps):g} of 10 shared" if overlaps and impl != "mocapforge_exhaustive"
                 else "(reference)")
        ratio = ("1" if impl == base else
                 f"**{fmt(med(rc))}x** ({fmt(min(rc))}-{fmt(max(rc))})")
        lines.append(
            f"| {label} | {fmt(med([cpu[(impl, s)] for s in have]) * 1e3, 1)} ms | {ratio} | "
            f"{fmt(med([wall[(impl, s)] for s in have]) * 1e3, 1)} ms | "
            f"{'1' if impl == base else fmt(med(rw)) + 'x'} | {agree} |")
    rounds = max(len(v[0]) for v in data.values())
    lines.append("")
    lines.append(
        f"{len(segs)} segments ({len(flat)} flat, skipped: mocapforge gives a flat segment a "
        f"plane without searching), {med([points[s] for s in segs]):.0f} foot points each "
        f"(median), 20,000 placements, {rounds} rounds. Times are medians over the segments of "
        f"each segment's median over rounds; ratios are taken per segment, then the median. CPU "
        f"time is the process's (all threads), wall time includes time descheduled by other load.")
    return lines


def build_table(out):
    recs = rows(os.path.join(out, "build.tsv"))
    if not recs:
        return []
    # build <label> <copies> <bytes> <frames> <threads> <wall s> <peak RSS kB> <rows> <exit>
    #       <cpu s> <disk> <stages> [<sync s> <user s> <sys s>]
    groups = collections.defaultdict(list)
    info = {}
    for r in recs:
        if r[0] != "build":
            continue
        key = (int(r[2]), int(r[5]))
        stages = {}
        if len(r) > 12 and r[12] not in ("", "?"):
            for item in r[12].split("/"):
                name, value = item.rsplit(" ", 1)
                stages[name] = float(value)
        sync = float(r[13]) if len(r) > 15 else 0.0
        user = float(r[14]) if len(r) > 15 else float("nan")
        system = float(r[15]) if len(r) > 15 else float("nan")
        groups[key].append((float(r[6]), int(r[7]), r[8], r[9], float(r[10]), r[11], stages,
                            float(r[6]) + sync, user, system))
        info[key] = (int(r[3]), int(r[4]))
    lines = ["| input | BVH frames | -j | wall time | wall + sync | frames/s (wall + sync) | "
             "CPU time (user + sys) | peak RSS | stage wall times | "
             "shard rows | work + out on disk | runs |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: |"]
    stage_s = {}
    wall = {}
    rss = {}
    cpus = {}
    durable = {}
    for key in sorted(groups, key=lambda k: (k[1], k[0])):
        copies, threads = key
        size, frames = info[key]
        g = groups[key]
        w = med([x[0] for x in g])
        m = med([x[1] for x in g])
        c = med([x[4] for x in g])
        d = med([x[7] for x in g])
        u = med([x[8] for x in g])
        sy = med([x[9] for x in g])
        rcs = {x[3] for x in g}
        wall[key], rss[key], cpus[key], durable[key] = w, m, c, d
        names = list(g[0][6])
        st = {n: med([x[6][n] for x in g if n in x[6]]) for n in names}
        stage_s[key] = st
        lines.append(
            f"| {size / 1e6:,.0f} MB ({copies} copies) | {frames:,} | {threads} | {w:.1f} s | "
            f"{d:.1f} s | {frames / d / 1e3:,.1f} k | {c:.1f} s ({u:.1f} + {sy:.1f}) | "
            f"{m / 1024:,.0f} MB | {', '.join(f'{n} {x:.1f}' for n, x in st.items())} s | "
            f"{g[0][2]} | "
            f"{g[0][5]} | {len(g)}"
            f"{'' if rcs == {'0'} else ' (exit ' + ','.join(sorted(rcs)) + ')'} |")
    notes = []
    copies = sorted({c for c, _ in groups})
    for threads in sorted({t for _, t in groups}):
        have = [c for c in copies if (c, threads) in wall]
        if len(have) >= 2:
            c0 = have[0]
            parts = []
            for c in have[1:]:
                parts.append(
                    f"{c / c0:g}x input: {wall[(c, threads)] / wall[(c0, threads)]:.2f}x wall "
                    f"time, {durable[(c, threads)] / durable[(c0, threads)]:.2f}x wall + sync, "
                    f"{cpus[(c, threads)] / cpus[(c0, threads)]:.2f}x CPU time, "
                    f"{rss[(c, threads)] / rss[(c0, threads)]:.2f}x peak RSS")
            notes.append(f"-j {threads}: " + "; ".join(parts))
    for c in copies:
        if (c, 1) in wall and (c, 2) in wall:
            a, b = stage_s[(c, 1)], stage_s[(c, 2)]
            notes.append(f"speed-up from -j 1 to -j 2 at {info[(c, 1)][0] / 1e6:,.0f} MB: "
                         f"**{wall[(c, 1)] / wall[(c, 2)]:.2f}x** (wall time); per stage "
                         + ", ".join(f"{n} {a[n] / b[n]:.2f}x" for n in a
                                     if n in b and b[n] > 0))
    lines.append("")
    lines += ["- " + n for n in notes]
    return lines


def main(argv):
    if len(argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    out = argv[1]
    machine = os.path.join(out, "machine.txt")
    if os.path.exists(machine):
        with open(machine) as f:
            print(f.read().rstrip())
        print()
    loads = rows(os.path.join(out, "load.tsv"))
    if loads:
        by = collections.defaultdict(list)
        for r in loads:
            if r[0] in ("parse", "fit", "build"):
                by[r[0]].append(float(r[1]))
        print("Load average (1 min) sampled every 10 s during each part: " + "; ".join(
            f"{k} {min(v):.1f}-{max(v):.1f} (median {med(v):.1f})" for k, v in by.items()))
        print()
    for title, table in (("BVH parse throughput", parse_table(out)),
                         ("Terrain fitting, 20,000 placements of 128 x 128-cell patches",
                          fit_table(out)),
                         ("Whole build (`mocapforge build`, the CMU clip repeated)",
                          build_table(out))):
        if table:
            print(f"### {title}\n")
            print("\n".join(table))
            print()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
