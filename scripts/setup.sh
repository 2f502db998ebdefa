#!/usr/bin/env bash
# Installs the Debian 12 packages video2mesh needs and builds it (Release,
# ccache) into build/. Idempotent: installs only what is missing, rebuilds
# only what changed.
#
#   scripts/setup.sh            packages for building and testing, then build
#   scripts/setup.sh --peers    also the peer tools that benchmarks and
#                               interoperability tests compare against
#   scripts/setup.sh --no-build packages only
set -euo pipefail
cd "$(dirname "$0")/.."

# What the code uses (DESIGN.md §5), and nothing else.
PACKAGES=(cmake ninja-build ccache g++ pkg-config
          libeigen3-dev libopencv-dev libopencv-contrib-dev libtbb-dev libspdlog-dev libfmt-dev
          nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev
          libcgal-dev libgmp-dev libmpfr-dev libembree-dev
          libtinygltf-dev libassimp-dev libceres-dev libopengv-dev
          clang libclang-rt-14-dev)  # the last two: libFuzzer (scripts/test.sh, docs/fuzzing.md)
# Peers: COLMAP (interoperability), OpenCV's Python bindings and Open3D
# (benchmark baselines), opencv-doc (the Middlebury Aloe pair), chromium
# (the report's headless browser test).
PEERS=(colmap python3-opencv python3-open3d opencv-doc chromium)

peers=0
build=1
for arg in "$@"; do
  case "$arg" in
    --peers) peers=1 ;;
    --no-build) build=0 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done

wanted=("${PACKAGES[@]}")
# Node.js and npm bundle the report's three.js viewer at build time. The
# machines come with Node.js 20 and its npm (not Debian's packages, whose npm
# would conflict with it), so Debian's are installed only when npm is absent.
command -v npm >/dev/null 2>&1 || wanted+=(nodejs npm)
[ "$peers" = 1 ] && wanted+=("${PEERS[@]}")
missing=()
for pkg in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ "${#missing[@]}" -gt 0 ]; then
  sudo=""
  [ "$(id -u)" != 0 ] && sudo=sudo
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

[ "$build" = 1 ] || exit 0

# Cache hits across checkouts in different folders (CI clones elsewhere).
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build -j "$(nproc)" | grep -v "^ninja: no work to do" || true
test "${PIPESTATUS[0]}" -eq 0
