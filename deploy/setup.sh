#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian 12 packages the project needs, then configures and builds it.
#   ./deploy/setup.sh [--no-install] [--build-dir DIR] [--build-type TYPE]
#                     [--sanitize address,undefined] [--compiler g++|clang++] [--jobs N]
#                     [--target T]...   (build only these targets; default: everything)
# Run as root (or with sudo available) for the apt step; --no-install skips it.
set -euo pipefail

usage() { sed -n '3,7p' "$0" | sed 's/^# \{0,1\}//'; }

install=1
build_dir=build
build_type=RelWithDebInfo
sanitize=""
compiler=""
jobs=$(nproc)
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --no-install) install=0 ;;
    --build-dir) build_dir=$2; shift ;;
    --build-type) build_type=$2; shift ;;
    --sanitize) sanitize=$2; shift ;;
    --compiler) compiler=$2; shift ;;
    --jobs) jobs=$2; shift ;;
    --target) targets+=(--target "$2"); shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "setup.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
  shift
done

# The verified package list (shared docs, DEPENDENCIES.md), plus ccache and tl::expected.
packages=(
  cmake ninja-build pkg-config g++ clang libclang-rt-14-dev libomp-14-dev ccache
  libembree-dev libtbb-dev libopenexr-dev libimath-dev python3-imath
  libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libsqlite3-dev sqlite3 libglm-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libtinyobjloader-dev
  libxxhash-dev libexpected-dev zlib1g-dev
  python3-numpy python3-matplotlib   # tests/bench/accuracy_time.py (issue 6 harness)
)

if [ "$install" = 1 ]; then
  sudo=""
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || { echo "setup.sh: run as root or install sudo" >&2; exit 1; }
    sudo=sudo
  fi
  echo "setup.sh: installing ${#packages[@]} Debian packages"
  $sudo apt-get -o DPkg::Lock::Timeout=600 update -q
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -q \
    --no-install-recommends "${packages[@]}"
fi

cd "$(dirname "$0")/.."
cmake_args=(-S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type")
[ -n "$sanitize" ] && cmake_args+=(-DCAUSTICS_SANITIZE="$sanitize")
[ -n "$compiler" ] && cmake_args+=(-DCMAKE_CXX_COMPILER="$compiler")
echo "setup.sh: configuring $build_dir ($build_type${sanitize:+, sanitize=$sanitize})"
cmake "${cmake_args[@]}"
echo "setup.sh: building with $jobs jobs"
cmake --build "$build_dir" --parallel "$jobs" "${targets[@]}"
echo "setup.sh: done. Run the tests with: ctest --test-dir $build_dir --output-on-failure"
