#!/usr/bin/env bash
# Installs Debian's libcgal-demo (CGAL's sample data, CC0 meshes) and extracts the closed,
# single-component CAD meshes listed in configs/datasets/cgal_meshes.json into data/cgal/
# (git-ignored). Idempotent: the package is installed only when missing, meshes already
# extracted are kept.
# Usage: scripts/get_cgal_meshes.sh            (as root, or a user with sudo)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/data/cgal"
TARBALL=/usr/share/doc/libcgal-dev/data.tar.gz
MESHES=(anchor anchor_dense cheese couplingdown cross cube-meshed dragknob fandisk fandisk_large
        handle helmet joint oblong part pinion pinion_small pipe rotor rotor_small spool tripod
        turbine)

if ! dpkg-query -W -f='${Status}' libcgal-demo 2>/dev/null | grep -q "install ok installed"; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
      echo "get_cgal_meshes.sh: not root and sudo is not available; run it as root" >&2; exit 1; fi
  fi
  echo "get_cgal_meshes.sh: installing libcgal-demo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends libcgal-demo
fi
if [ ! -f "$TARBALL" ]; then
  echo "get_cgal_meshes.sh: $TARBALL not found after installing libcgal-demo" >&2; exit 1
fi

mkdir -p "$OUT"
missing=()
for m in "${MESHES[@]}"; do
  [ -s "$OUT/$m.off" ] || missing+=("data/meshes/$m.off")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "get_cgal_meshes.sh: all ${#MESHES[@]} meshes are in $OUT"
  exit 0
fi
# Extract into a temporary folder first, then move, so an interrupted run leaves no partial file.
TMP="$(mktemp -d "$OUT/.extract.XXXXXX")"
trap 'rm -rf "$TMP"' EXIT
tar -xzf "$TARBALL" -C "$TMP" "${missing[@]}"
for f in "${missing[@]}"; do
  mv "$TMP/$f" "$OUT/$(basename "$f")"
done
echo "get_cgal_meshes.sh: extracted ${#missing[@]} meshes into $OUT"
