#!/usr/bin/env bash
# Install the peer codes the benchmarks compare against (docs/performance.md), from Debian's packages:
#   openfoam  (interFoam, blockMesh, setFields, decomposePar; run/bench_dam_break.py --peer)
#   liggghts  (run/bench_dem.py --peer)
# Not part of the README's two set-up commands.  Idempotent: installs only what is missing.
# Run as root (or with sudo):  bash run/setup_peers.sh
set -euo pipefail
want=()
for pkg in openfoam liggghts; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        want+=("$pkg")
    fi
done
if [ ${#want[@]} -gt 0 ]; then
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${want[@]}"
fi
# Where Debian's OpenFOAM keeps its environment; the benchmark sources it itself.
for f in /usr/share/openfoam/etc/bashrc /usr/lib/openfoam/openfoam*/etc/bashrc; do
    [ -f "$f" ] && { echo "OpenFOAM environment: $f"; break; }
done
command -v liggghts >/dev/null && echo "LIGGGHTS: $(command -v liggghts)"
echo "peers installed: openfoam $(dpkg-query -W -f='${Version}' openfoam), liggghts $(dpkg-query -W -f='${Version}' liggghts)"
