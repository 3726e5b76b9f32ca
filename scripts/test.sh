#!/usr/bin/env bash
# README command 2: installs what is missing, builds, and runs the default test suite
# (everything except tests labelled `long`; run those with: ctest --test-dir build -L long).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
build="${RFEPS_BUILD_DIR:-$root/build}"
ctest --test-dir "$build" --output-on-failure -LE long -j "${RFEPS_JOBS:-$(nproc)}" "$@"
