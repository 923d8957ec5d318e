#!/usr/bin/env bash
# Installs the Debian packages tactex needs, in three sets:
#   (none)   everything `make test` needs: the CLI's set below and the tests' and
#            benchmarks' (GoogleTest, Google Benchmark, python3, Chromium, the Python module's)
#   --demo   only what building and running the library and the CLI needs (`make demo`):
#            no test framework, no browser, no Python module (on a fresh machine of the
#            project's kind, 29 MB to download instead of 159 MB; docs/performance.md)
#   --fuzz   what `make fuzz` needs beyond the full set: clang and its runtime libraries
#            (libFuzzer, ASan, UBSan), which `make test` does not
# Idempotent and quiet when everything is present; uses sudo when not run as root.
set -euo pipefail

# The library and the CLI: compilers, CMake and every library the build links or includes,
# three.js (which `tactex view` embeds at build time) and gnuplot (which `tactex report` runs).
cli_packages=(
  build-essential cmake pkg-config
  libeigen3-dev
  libassimp-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libmujoco-dev libqhull-dev   # mujoco's CMake config names /usr/include/libqhull_r
  libyaml-cpp-dev
  libcli11-dev
  nlohmann-json3-dev
  libboost-dev libboost-math-dev
  libcmark-gfm-dev libcmark-gfm-extensions-dev   # tactex report renders report.md as HTML
  libjs-three   # three.js r111, which `tactex view` embeds in its pages
  gnuplot-nox   # tactex report draws its figures with gnuplot (pngcairo terminal)
  libbullet-extras-dev   # libHACD, the convex decomposition of `tactex synthesize`
)
# The tests and benchmarks on top of that.
test_packages=(
  libgtest-dev libgmock-dev
  libbenchmark-dev
  python3       # the CLI tests (tests/cli/*.sh) check JSON with it
  chromium fonts-dejavu-core   # the viewer's browser test (tests/cli/viewer_test.py), headless
  # The Python module (python/, docs/python.md), built for and tested on Debian's python3.
  python3-dev pybind11-dev python3-numpy
)

case "${1:-}" in
  --fuzz) packages=(clang libclang-rt-dev) ;;
  --demo) packages=("${cli_packages[@]}") ;;
  "") packages=("${cli_packages[@]}" "${test_packages[@]}") ;;
  *) echo "usage: $0 [--demo|--fuzz]" >&2; exit 2 ;;
esac

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# A fresh machine has no package lists; refresh them once when a package cannot be found.
if ! $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null 2>&1; then
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
