#!/usr/bin/env bash
# Installs every Debian package rfeps needs (build tools included). Idempotent: packages that are
# already installed are skipped, and nothing is run when all are present.
# Usage: scripts/setup.sh            (as root, or a user with sudo)
set -euo pipefail

PACKAGES=(
  # build tools
  build-essential cmake pkg-config ccache git
  # libraries (all found with find_package)
  libeigen3-dev        # linear algebra
  libnanoflann-dev     # k-d tree
  libcgal-dev          # regular triangulation (power diagram), I/O, mesh checks
  libembree-dev        # closest-point queries in the evaluation
  libopen3d-dev        # screened Poisson reconstruction (Kazhdan's PoissonRecon inside Open3D)
  liblbfgspp-dev       # L-BFGS(-B) quasi-Newton solver for the paper's optimizations
  libtbb-dev           # required by Embree's and Open3D's CMake packages
  nlohmann-json3-dev   # JSON configs and reports
  libcli11-dev         # command line
  libyaml-cpp-dev      # ABC feature files (.yml) in the ground truth
  libgtest-dev libgmock-dev  # tests
  libbenchmark-dev     # benchmarks
  libstb-dev           # PNG writing (stb_image_write) and text (stb_truetype) of rfeps render
  fonts-dejavu-core    # the font of the renders' labels
  python3 python3-matplotlib # bench table and plot script
  chromium             # the browser test of rfeps report --html (label browser)
  slurm-wlm munge      # the tests of rfeps slurm start a one-node SLURM cluster (label slurm)
  meshlab xvfb xauth   # external-method examples: MeshLab's meshlabserver under xvfb-run (configs/external/)
  python3-open3d       # external-method example: Open3D's ball pivoting (configs/external/open3d_reconstruct.py)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup.sh: not root and sudo is not available; run it as root" >&2; exit 1; fi
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup.sh: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

echo "setup.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
