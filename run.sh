#!/usr/bin/env bash
# mocapforge set-up and entry points on Debian 12.
#   ./run.sh demo   install what is missing, build, run the main job on the bundled samples
#   ./run.sh test   install what is missing, build, run the whole test suite
#   ./run.sh build  install what is missing and build only
# Packages are installed with apt-get when run as root; otherwise the exact apt-get line is
# printed and the script stops. The build goes to build/ (Release, all cores).
set -euo pipefail
cd "$(dirname "$0")"

# Debian 12 packages the build, the tests and the Python checks need (see README, "Dependencies").
PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev libhdf5-dev libembree-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang
  python3-h5py python3-numpy python3-torch chromium
  parallel
  # A throw-away single-node Slurm cluster for the job-array test (scripts/slurm_cluster.sh).
  slurmctld slurmd slurm-client munge
)

install_missing() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "mocapforge needs these Debian packages; install them with:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "installing: ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

build() {
  install_missing
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${MOCAPFORGE_CMAKE_ARGS:-} >/dev/null
  cmake --build build -j "$(nproc)"
}

case "${1:-}" in
  build)
    build
    ;;
  demo)
    build
    build/mocapforge inspect samples/cmu/01_01_excerpt.bvh | tail -n 8
    build/mocapforge build samples/demo.toml
    build/mocapforge verify out/demo
    ;;
  test)
    build
    ctest --test-dir build --output-on-failure -j "$(nproc)"
    ;;
  *)
    echo "usage: ./run.sh demo|test|build" >&2
    exit 2
    ;;
esac
