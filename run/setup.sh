#!/usr/bin/env bash
# Idempotent set-up of cipedem on Debian 12 (docs/architecture.md, Conventions: Environment).
#
# Installs Debian's PETSc/petsc4py (with hypre), mpi4py, parallel HDF5 + h5py, Open MPI and
# matplotlib, then makes a venv (.venv, from Debian's /usr/bin/python3 with the system site
# packages, so it sees those builds) with numba and pytest from PyPI, and installs cipedem in
# editable form.  When everything is already there it only checks and returns in seconds.
#
# Usage: source run/env.sh after this (run/main.sh and run/test.sh do both).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$here/.venv"
stamp="$venv/.cipedem-setup"
want="$(cat "$here/run/setup.sh" "$here/pyproject.toml" | sha1sum | cut -d' ' -f1)"

debs=(python3-petsc4py python3-mpi4py python3-h5py-mpi openmpi-bin libopenmpi-dev
      python3-venv python3-numpy python3-matplotlib
      # output checks (tests/io): ParaView 5.11's three XDMF readers through pvpython (Debian's
      # python3-vtk9 has no XDMF reader), h5dump, Pillow for GIF animations; xvfb for the
      # headless screenshot (run/screenshot.py).  About 80 MB to fetch, 0.7 GB installed, 40 s.
      paraview python3-paraview hdf5-tools python3-pil xvfb)

missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing Debian packages: ${missing[*]}"
  sudo_=""; [ "$(id -u)" -ne 0 ] && sudo_="sudo"
  $sudo_ apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# `cipedem` on the PATH of a fresh login shell (issue 26): a symbolic link to the venv's console
# script, in /usr/local/bin as root (on every login PATH), else in ~/.local/bin (which Debian's
# ~/.profile puts on the PATH when the folder exists at login).  The last checkout set up owns
# the link; a shell that sourced run/env.sh runs its own checkout's .venv/bin/cipedem first.
link_cipedem() {
  local bin target="$venv/bin/cipedem"
  [ -x "$target" ] || return 0
  if [ -n "${CIPEDEM_BIN_DIR:-}" ]; then bin="$CIPEDEM_BIN_DIR"      # another folder on the PATH (and the test's)
  elif [ "$(id -u)" -eq 0 ]; then bin=/usr/local/bin; else bin="$HOME/.local/bin"; fi
  mkdir -p "$bin"
  local link="$bin/cipedem"
  if [ -e "$link" ] && [ ! -L "$link" ]; then
    echo "[setup] $link exists and is not a link: left alone; run $target (or source run/env.sh)"
    return 0
  fi
  if [ "$(readlink "$link" 2>/dev/null)" != "$target" ]; then
    [ -L "$link" ] && echo "[setup] $link pointed to $(readlink "$link"); now to this checkout"
    ln -sfn "$target" "$link"
    echo "[setup] cipedem linked: $link -> $target"
  fi
}

# pip's configuration on some machines names a local index (file://...) that lacks these
# packages; pip then warns once per package ("Location ... is ignored: it is neither a file
# nor a directory") and installs them from the other indexes.  The warning says nothing about
# this project: drop exactly those lines, keep every other message and pip's exit status.
quiet_pip() {
  { "$venv/bin/python" -m pip "$@" 2>&1 1>&3 3>&- | { grep -v "is ignored: it is neither a file nor a directory" || true; } >&2; } 3>&1
}

if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -x "$venv/bin/python" ]; then
  link_cipedem
  exit 0
fi

echo "[setup] building the Python environment in $venv"
[ -x "$venv/bin/python" ] || /usr/bin/python3 -m venv --system-site-packages "$venv"
npver="$(/usr/bin/python3 -c 'import numpy; print(numpy.__version__)')"
# Keep NumPy at Debian's version: petsc4py, mpi4py and h5py are built against it.
echo "numpy==$npver" > "$venv/constraints.txt"
quiet_pip install -q --disable-pip-version-check -c "$venv/constraints.txt" \
    "numba==0.60.0" "pytest>=7"
quiet_pip install -q --disable-pip-version-check --no-build-isolation --no-deps -e "$here"
PETSC_DIR=/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real H5PY_ALWAYS_USE_MPI=1 \
  "$venv/bin/python" -c "import petsc4py, mpi4py, h5py, numba, cipedem; from petsc4py import PETSc; assert h5py.get_config().mpi, 'h5py without MPI'"
# Compile the numba kernels once, into .numba_cache (run/env.sh), so that a new user's first
# run does not wait for them (10-30 s): one short run each of the fluid, a coupled scene with a
# bonded body, and loose grains.
echo "[setup] compiling the kernels (a minute, once)"
(
  source "$here/run/env.sh"
  cd "$here"
  tmp="$(mktemp -d)"
  trap 'rm -rf "$tmp"' EXIT
  # each run into a folder of its own: a run refuses a folder that holds another run's files
  warm() { python "$@" --quiet --output "$tmp/$(basename "$1" .py)" >"$tmp/log" 2>&1 || { cat "$tmp/log"; exit 1; }; }
  warm cases/dam_break.py --cells 16 --max-steps 2
  warm cases/concave_body.py --variant a --cells 40 --max-steps 2
  warm cases/granular_collapse.py --end-time 0.002
)
echo "$want" > "$stamp"
link_cipedem
echo "[setup] done"
