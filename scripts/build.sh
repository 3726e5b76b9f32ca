#!/usr/bin/env bash
# Configures and builds rfeps (Release, OpenMP) into ./build (or $RFEPS_BUILD_DIR).
# Extra arguments are passed to CMake's configure step, e.g. -DRFEPS_SANITIZE=ON.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RFEPS_BUILD_DIR:-$root/build}"
jobs="${RFEPS_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${RFEPS_BUILD_TYPE:-Release}" "$@" >"$build.configure.log" || { cat "$build.configure.log" >&2; exit 1; }
cmake --build "$build" -j "$jobs"
