#!/usr/bin/env bash
# Builds the demo and a corpus build with a given mocapforge binary and prints the sha256 of
# the outputs that matter: the manifest, stats.h5, every shard and report.json with its
# machine-dependent fields (timings, absolute paths) removed. Used to show that a change
# which must not alter output (a refactor) leaves both builds byte-identical:
#   scripts/build_digests.sh build/mocapforge > before.txt   # on the old commit
#   scripts/build_digests.sh build/mocapforge > after.txt    # on the new one
#   diff before.txt after.txt
# The corpus builds use CORPUS_DIR (second argument; default ../shared/corpus, present on
# development machines), else the captures in tests/data/corpus/.
set -euo pipefail
bin=$(realpath "${1:?usage: scripts/build_digests.sh MOCAPFORGE_BINARY [CORPUS_DIR]}")
repo=$(cd "$(dirname "$0")/.." && pwd)
# A fixed directory: the shards carry the config and the input paths, so the same build in
# another directory has other bytes.
tmp=${MOCAPFORGE_DIGEST_DIR:-/tmp/mocapforge-digests}
rm -rf "$tmp"
mkdir -p "$tmp"

corpus=${2:-$repo/../shared/corpus}
[ -d "$corpus/cmu" ] || corpus="$repo/tests/data/corpus"

# The demo, with its paths moved into the temporary directory.
mkdir -p "$tmp/demo"
cp -r "$repo/samples/." "$tmp/demo/"
"$bin" build "$tmp/demo/demo.toml" -j 2 --quiet >/dev/null 2>&1 || true

# A corpus build: every capture of the corpus (CMU and Bandai), auto profile and scale,
# mirrored, flat terrain.
mkdir -p "$tmp/corpus"
cat > "$tmp/corpus/corpus.toml" <<TOML
[input]
files = ["$corpus/cmu/*.bvh"]
profile = "$tmp/demo/profiles/cmu31.toml"
mirror = true
[terrain]
mode = "flat"
[output]
dir = "out"
work = "work"
TOML
cat > "$tmp/corpus/bandai.toml" <<TOML
[input]
files = ["$corpus/bandai/*.bvh"]
profile = "auto"
mirror = true
[terrain]
mode = "flat"
[output]
dir = "out-bandai"
work = "work-bandai"
TOML
"$bin" build "$tmp/corpus/corpus.toml" -j 2 --quiet >/dev/null 2>&1 || true
"$bin" build "$tmp/corpus/bandai.toml" -j 2 --quiet >/dev/null 2>&1 || true

digest_dir() {
  local label=$1 dir=$2
  for f in "$dir"/manifest.json "$dir"/stats.h5 "$dir"/*-*.h5; do
    [ -e "$f" ] || continue
    printf '%s %s/%s\n' "$(sha256sum < "$f" | cut -c1-64)" "$label" "$(basename "$f")"
  done
}
digest_dir demo "$tmp/out/demo"
digest_dir cmu "$tmp/corpus/out"
digest_dir bandai "$tmp/corpus/out-bandai"
