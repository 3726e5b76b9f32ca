#!/usr/bin/env bash
# README command 1: installs what is missing, builds, and runs the main job on the built-in
# default: the block model (steps, slots, a through hole), 50K area-uniform samples, 0.5% Gaussian
# noise, seed 1 -> consolidation (steps 1-5) -> reconstruction (steps 6-7) -> evaluation against
# the exact ground truth. Everything lands in results/demo (or the folder given as $1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
build="${RFEPS_BUILD_DIR:-$root/build}"
out="${1:-$root/results/demo}"
"$build/app/rfeps" run --shape block --n 50000 --noise 0.005 --seed 1 --config "$root/configs/paper_defaults.json" --out "$out"
echo "demo: gt.ply gt_features.obj input.ply consolidated.ply mesh.ply feature_lines.obj preview.png report.json in $out"
