#!/usr/bin/env bash
# README command 1: installs what is missing, builds, and runs the main job on the built-in
# default: the block model, 50K points, 0.5% Gaussian noise, seed 1, results in results/demo.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
build="${RFEPS_BUILD_DIR:-$root/build}"
out="${1:-$root/results/demo}"
mkdir -p "$out"
"$build/app/rfeps" shapes --name block --out "$out/gt.ply" --features "$out/gt_features.obj"
"$build/app/rfeps" sample --mesh "$out/gt.ply" --n 50000 --noise 0.005 --seed 1 --out "$out/input.ply"
echo "demo: wrote $out/gt.ply, $out/gt_features.obj, $out/input.ply"
