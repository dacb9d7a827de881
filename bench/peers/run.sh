#!/usr/bin/env bash
# mocapforge against its peers, side by side in one run (bench/README.md, "Against peers"):
#  1. BVH parse throughput: formats::ParseBvh vs Assimp's importer vs numpy's loadtxt of the
#     MOTION block, on the same files (cmu/01_01.bvh and bandai/*.bvh of the shared corpus);
#  2. terrain fitting of the same segments: pipeline::FitSegment (1 thread) vs PFNN's patch
#     scoring in numpy, 20,000 placements of 128 x 128-cell patches;
#  3. the whole build (`mocapforge build`) on the corpus's CMU clip repeated to about 1 GB
#     (one dataset needs one skeleton, so the Bandai files cannot join it): frames/s, speed-up
#     from -j 1 to -j 2, wall time and peak RSS at 1x, 2x and 4x input.
# then prints the table of ratios (bench/peers/summarize.py), also saved as OUT/table.md.
#
#   bench/peers/run.sh                 # everything (~20 min on 2 quiet cores, 40+ under load)
#   PARTS="parse fit" bench/peers/run.sh
#
# Environment (all optional):
#   BUILD_DIR    CMake build directory (default <repo>/build; configured Release with
#                MOCAPFORGE_BENCH=ON if it has no CMakeCache.txt yet)
#   OUT          results and scratch files (default /tmp/mocapforge-peers); the 1 GB corpus
#                copy (hard links for the smaller sizes) and the build outputs go here
#   PYTHON       a python3 with numpy (default /usr/bin/python3, Debian's python3-numpy)
#   CORPUS       the corpus directory (default <repo>/../shared/corpus)
#   PARTS        which parts to run: any of "parse fit build" (default all three)
#   PARSE_ROUNDS rounds of the three parsers, interleaved (default 5)
#   FIT_ROUNDS   rounds of the fitting comparison (default 3)
#   BUILD_FILES  the files the build corpus repeats (default the CMU clip, cmu/01_01.bvh)
#   SIZES        build input sizes as multiples of BASE_COPIES copies (default "1 2 4")
#   BASE_COPIES  copies at 1x (default 120: 01_01.bvh is 2.07 MB, so 248 MB; 4x = 994 MB)
#   SCALING_J    threads of the 1x/2x/4x series (default 2)
#   SPEEDUP_AT   sizes (multiples) also built with -j 1 for the speed-up (default "1 4")
#   BUILD_ROUNDS builds per size and thread count (default 1)
#   BUILD_OUT    where each build writes its work and out directories (default OUT/runs; they
#                are deleted after each build, up to 21 GB at 4x)
#   NO_BUILD=1   use the programs already built in BUILD_DIR (no cmake --build)
# Needs root (or sudo) only when libassimp-dev or python3-numpy is missing.
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD_DIR=${BUILD_DIR:-$REPO/build}
OUT=${OUT:-/tmp/mocapforge-peers}
PYTHON=${PYTHON:-/usr/bin/python3}
CORPUS=${CORPUS:-$REPO/../shared/corpus}
PARTS=${PARTS:-parse fit build}
PARSE_ROUNDS=${PARSE_ROUNDS:-5}
FIT_ROUNDS=${FIT_ROUNDS:-3}
SIZES=${SIZES:-1 2 4}
BASE_COPIES=${BASE_COPIES:-120}
SCALING_J=${SCALING_J:-2}
SPEEDUP_AT=${SPEEDUP_AT:-1 4}
BUILD_ROUNDS=${BUILD_ROUNDS:-1}
BUILD_OUT=${BUILD_OUT:-$OUT/runs}
PEERS=$REPO/bench/peers
FILES=("$CORPUS/cmu/01_01.bvh" "$CORPUS"/bandai/*.bvh)
read -r -a BUILD_FILES <<< "${BUILD_FILES:-$CORPUS/cmu/01_01.bvh}"

log() { printf '[run.sh %(%H:%M:%S)T] %s\n' -1 "$*" >&2; }
has_part() { [[ " $PARTS " == *" $1 "* ]]; }
as_root() { if [[ $(id -u) -eq 0 ]]; then "$@"; else sudo "$@"; fi; }
apt_install() {
  as_root apt-get install -y -qq --no-install-recommends "$@" ||
    { as_root apt-get update -qq && as_root apt-get install -y -qq --no-install-recommends "$@"; }
}

# ---- dependencies and build -----------------------------------------------------------------
if ! dpkg -s libassimp-dev >/dev/null 2>&1; then
  log "installing libassimp-dev"
  apt_install libassimp-dev
fi
if ! "$PYTHON" -c 'import numpy' 2>/dev/null; then
  log "installing python3-numpy ($PYTHON has no numpy)"
  apt_install python3-numpy
  PYTHON=/usr/bin/python3
fi
[[ -x /usr/bin/time ]] || apt_install time
if [[ ! -f $BUILD_DIR/CMakeCache.txt ]]; then
  cmake -S "$REPO" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DMOCAPFORGE_BENCH=ON >&2
elif [[ ${NO_BUILD:-0} != 1 ]]; then
  cmake "$BUILD_DIR" >/dev/null  # picks up Assimp if it was installed since
fi
if [[ ${NO_BUILD:-0} != 1 ]]; then
  log "building mocapforge mocapforge_bvh assimp_bvh terrain_peer in $BUILD_DIR"
  cmake --build "$BUILD_DIR" -j 2 --target mocapforge mocapforge_bvh assimp_bvh terrain_peer >&2
fi
BIN=$BUILD_DIR

mkdir -p "$OUT"
{
  echo "Machine: nproc = $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)" \
       "($(grep -m1 'cpu MHz' /proc/cpuinfo | cut -d: -f2 | xargs) MHz)," \
       "Debian $(cat /etc/debian_version), $(g++ --version | head -1)," \
       "CMake $(grep -m1 CMAKE_BUILD_TYPE: "$BUILD_DIR/CMakeCache.txt" | cut -d= -f2)," \
       "Assimp $(dpkg-query -W -f='${Version}' libassimp-dev)," \
       "numpy $("$PYTHON" -c 'import numpy; print(numpy.__version__)')" \
       "(Python $("$PYTHON" -c 'import platform; print(platform.python_version())'))."
  echo "Commit $(git -C "$REPO" rev-parse --short HEAD 2>/dev/null || echo '?')" \
       "$(git -C "$REPO" diff --quiet HEAD 2>/dev/null || echo '(with uncommitted changes)'), $(date -u '+%Y-%m-%d %H:%M UTC')."
} > "$OUT/machine.txt"

# ---- load average sampler --------------------------------------------------------------------
touch "$OUT/load.tsv"  # keeps the samples of parts not run this time
for part in $PARTS; do sed -i "/^$part\t/d" "$OUT/load.tsv"; done
echo setup > "$OUT/.part"
( while sleep 10; do
    printf '%s\t%s\n' "$(cat "$OUT/.part")" "$(cut -d' ' -f1 /proc/loadavg)" >> "$OUT/load.tsv"
  done ) &
SAMPLER=$!
trap 'kill "$SAMPLER" 2>/dev/null || true' EXIT
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1  # numpy's side: 1 core too

# ---- 1. BVH parse throughput -----------------------------------------------------------------
if has_part parse; then
  echo parse > "$OUT/.part"
  : > "$OUT/parse.tsv"
  for ((r = 1; r <= PARSE_ROUNDS; ++r)); do
    log "parse round $r/$PARSE_ROUNDS"
    "$BIN/bench/mocapforge_bvh" "${FILES[@]}" >> "$OUT/parse.tsv"
    "$BIN/bench/assimp_bvh" "${FILES[@]}" >> "$OUT/parse.tsv"
    "$PYTHON" "$PEERS/numpy_bvh.py" "${FILES[@]}" >> "$OUT/parse.tsv"
  done
fi

# ---- 2. terrain fitting ----------------------------------------------------------------------
if has_part fit; then
  echo fit > "$OUT/.part"
  mkdir -p "$OUT/terrain"
  : > "$OUT/fit.tsv"
  for ((r = 1; r <= FIT_ROUNDS; ++r)); do
    log "fit round $r/$FIT_ROUNDS: mocapforge"
    if ((r == 1)); then
      "$BIN/bench/terrain_peer" --dump "$OUT/terrain" >> "$OUT/fit.tsv"
    else
      "$BIN/bench/terrain_peer" >> "$OUT/fit.tsv"
    fi
    log "fit round $r/$FIT_ROUNDS: numpy (PFNN's patch array)"
    "$PYTHON" "$PEERS/numpy_pfnn_fit.py" "$OUT/terrain" --mode pfnn >> "$OUT/fit.tsv"
    log "fit round $r/$FIT_ROUNDS: numpy (source maps)"
    "$PYTHON" "$PEERS/numpy_pfnn_fit.py" "$OUT/terrain" --mode sources --reps 1 >> "$OUT/fit.tsv"
  done
fi

# ---- 3. whole build --------------------------------------------------------------------------
if has_part build; then
  echo build > "$OUT/.part"
  max=0
  for s in $SIZES; do ((s > max)) && max=$s; done
  copies_max=$((max * BASE_COPIES))
  corpus_out=$OUT/corpus
  # Real copies for the largest size, hard links (other names, same bytes) for the smaller.
  stamp=$corpus_out/.copies-$copies_max-$(cat "${BUILD_FILES[@]}" | cksum | cut -d' ' -f1)
  if [[ ! -f $stamp ]]; then
    log "writing $copies_max copies of ${BUILD_FILES[*]} to $corpus_out"
    rm -rf "$corpus_out"
    for ((c = 0; c < copies_max; ++c)); do
      d=$(printf '%s/all/c%04d' "$corpus_out" "$c")
      mkdir -p "$d"
      cp "${BUILD_FILES[@]}" "$d/"
    done
    touch "$stamp"
  fi
  frames_per_copy=0
  for f in "${BUILD_FILES[@]}"; do
    frames_per_copy=$((frames_per_copy + $(grep -m1 -a 'Frames:' "$f" | tr -dc '0-9')))
  done
  bytes_per_copy=$(cat "${BUILD_FILES[@]}" | wc -c)
  : > "$OUT/build.tsv"
  run_build() {  # size threads round
    local size=$1 threads=$2 round=$3 copies=$(($1 * BASE_COPIES))
    local dir=$corpus_out/x$size label=x$size-j$threads-r$round
    if [[ ! -d $dir ]]; then
      for ((c = 0; c < copies; ++c)); do
        mkdir -p "$(printf '%s/c%04d' "$dir" "$c")"
        ln "$(printf '%s/all/c%04d' "$corpus_out" "$c")"/*.bvh "$(printf '%s/c%04d/' "$dir" "$c")"
      done
    fi
    local run=$BUILD_OUT/$label
    rm -rf "$run" && mkdir -p "$run"
    # samples/demo.toml, pointed at the copies; profile "auto" (samples/profiles/cmu31.toml
    # fits only the CMU skeleton, "auto" any BUILD_FILES).
    cat > "$run/build.toml" <<TOML
[input]
files = ["$dir/**/*.bvh"]
profile = "auto"
scale = "auto"
up = "y"
fps = 60
mirror = true

[labels]
contact_velocity = 0.15
contact_height = 0.05
gait = "auto"

[terrain]
mode = "flat"

[features]
layout = "mcst"
past_frames = [1, 10, 20, 30, 40]

[output]
dir = "$run/out"
work = "$run/work"
shard_rows = 100000
val_fraction = 0.1
seed = 1
TOML
    cat "$dir"/*/*.bvh > /dev/null  # warm page cache: the inputs are read from memory
    sync  # earlier writes are on disk before the clock starts
    log "build $label: $copies copies, $((copies * bytes_per_copy / 1000000)) MB, -j $threads"
    local rc=0
    /usr/bin/time -v -o "$run/time.txt" "$BIN/mocapforge" build "$run/build.toml" -j "$threads" \
      --force --quiet > "$run/stdout.txt" 2> "$run/stderr.txt" || rc=$?
    # The build returns once its files are in the page cache; `sync` is the rest of the time to
    # have them on disk. Up to the kernel's dirty limit (about 4.6 GB here) a build can finish
    # before its output is written, so only wall + sync compares sizes fairly.
    local t0 t1 sync_s
    t0=$(date +%s.%N)
    sync
    t1=$(date +%s.%N)
    sync_s=$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.2f", b - a}')
    local wall rss cpu rows user sys stages
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0;
           for (i = 1; i <= n; ++i) s = s * 60 + p[i]; print s}' "$run/time.txt")
    rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$run/time.txt")
    cpu=$(awk -F': ' '/(User|System) time \(seconds\)/ {s += $2} END {print s}' "$run/time.txt")
    user=$(awk -F': ' '/User time \(seconds\)/ {print $2}' "$run/time.txt")
    sys=$(awk -F': ' '/System time \(seconds\)/ {print $2}' "$run/time.txt")
    # "build: 2530 train rows (2 clips) + 0 val rows (0 clips) ..."
    rows=$(sed -n 's/^build: \([0-9]*\) train rows .* + \([0-9]*\) val rows.*/\1 \2/p' \
           "$run/stderr.txt" | awk '{print $1 + $2}')
    # "build: time ingest 5.63 s, label 0.54 s, ...; total 29.08 s" -> "ingest 5.63/label 0.54/..."
    stages=$(sed -n 's/^build: time \(.*\); total.*/\1/p' "$run/stderr.txt" |
             sed 's/ s, /\//g; s/ s$//')
    # build <label> <copies> <bytes> <frames> <threads> <wall s> <peak RSS kB> <rows> <exit>
    #       <cpu s> <disk> <stage seconds: "ingest 5.63/label 0.54/..."> <sync s> <user s> <sys s>
    printf 'build\t%s\t%d\t%d\t%d\t%d\t%s\t%s\t%s\t%d\t%s\t%s\t%s\t%s\t%s\t%s\n' "$label" \
      "$copies" $((copies * bytes_per_copy)) $((copies * frames_per_copy)) "$threads" "$wall" \
      "$rss" "${rows:-?}" "$rc" "$cpu" "$(du -sh "$run" | cut -f1)" "${stages:-?}" "$sync_s" \
      "$user" "$sys" >> "$OUT/build.tsv"
    log "build $label: exit $rc, $wall s (+ sync $sync_s s), peak RSS $rss kB"
    rm -rf "$run/work" "$run/out"  # GBs at 4x; the logs stay
  }
  for ((r = 1; r <= BUILD_ROUNDS; ++r)); do
    for s in $SIZES; do
      run_build "$s" "$SCALING_J" "$r"
      if [[ " $SPEEDUP_AT " == *" $s "* && $SCALING_J != 1 ]]; then run_build "$s" 1 "$r"; fi
    done
  done
fi

echo finished > "$OUT/.part"
"$PYTHON" "$PEERS/summarize.py" "$OUT" | tee "$OUT/table.md"
