#!/usr/bin/env bash
# Extracts the closed CAD meshes of Debian's libcgal-demo (CC0) into data/cgal/meshes/, where
# configs/datasets/cgal.json and cgal4.json expect them.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
archive=/usr/share/doc/libcgal-dev/data.tar.gz
if [ ! -f "$archive" ]; then
  echo "extract_cgal_meshes: $archive not found (install the Debian package libcgal-demo)" >&2
  exit 1
fi
names="anchor anchor_dense cheese couplingdown cross cube-meshed dragknob fandisk fandisk_large handle
helmet joint oblong part pinion pinion_small pipe rotor rotor_small spool tripod turbine"
dest="$root/data/cgal"
mkdir -p "$dest"
members=()
for n in $names; do members+=("data/meshes/$n.off"); done
tar -xzf "$archive" -C "$dest" --strip-components=1 "${members[@]}"
echo "extract_cgal_meshes: $(ls "$dest/meshes" | wc -l) meshes in $dest/meshes"
