#!/usr/bin/env bash
# Installs every Debian package that tactex's build, tests and benchmarks need; with
# --fuzz, instead what `make fuzz` needs beyond them: clang and its runtime libraries
# (libFuzzer, ASan, UBSan), which `make test` does not.
# Idempotent and quiet when everything is present; uses sudo when not run as root.
set -euo pipefail

if [ "${1:-}" = "--fuzz" ]; then
  packages=(clang libclang-rt-dev)
else
  packages=(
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
  libgtest-dev libgmock-dev
  libbenchmark-dev
  gnuplot-nox   # tactex report draws its figures with gnuplot (pngcairo terminal)
  python3       # the CLI tests (tests/cli/*.sh) check JSON with it
  libjs-three   # three.js r111, which `tactex view` embeds in its pages
  chromium fonts-dejavu-core   # the viewer's browser test (tests/cli/viewer_test.py), headless
  # The Python module (python/, docs/python.md), built for and tested on Debian's python3.
  python3-dev pybind11-dev python3-numpy
)
fi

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
