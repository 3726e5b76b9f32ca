#!/usr/bin/env bash
# Regenerates the README's gallery (docs/images/gallery/): rfeps run's preview.png of the built-in
# block and CGAL's fandisk, anchor, part and rotor (scripts/get_cgal_meshes.sh), 50K points, clean and
# at 0.5% noise, seed 1, default configuration.
# Usage: scripts/make_gallery.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rfeps="${1:-$root/build}/app/rfeps"
out="$root/docs/images/gallery"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"
for noise in 0 0.005; do
  "$rfeps" run --shape block --n 50000 --noise "$noise" --seed 1 --out "$work/block_$noise" > /dev/null
  cp "$work/block_$noise/preview.png" "$out/block_noise$noise.png"
  for m in fandisk anchor part rotor; do
    mesh="$root/data/cgal/$m.off"
    [ -f "$mesh" ] || { echo "make_gallery: $mesh missing (run scripts/get_cgal_meshes.sh)" >&2; exit 1; }
    "$rfeps" sample --mesh "$mesh" --n 50000 --noise "$noise" --seed 1 --out "$work/${m}_$noise.ply" > /dev/null
    "$rfeps" run --in "$work/${m}_$noise.ply" --gt "$mesh" --out "$work/${m}_$noise" > /dev/null
    cp "$work/${m}_$noise/preview.png" "$out/${m}_noise$noise.png"
  done
done
echo "make_gallery: $(ls "$out" | wc -l) pictures in $out"
