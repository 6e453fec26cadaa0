"""LIGGGHTS (3.8, Debian's ``liggghts``; ``bash run/setup_peers.sh``) on cipedem's peer DEM scene.

:func:`build` writes the particles as a LIGGGHTS data file (``read_data``: both codes start
from the same settled packing, at rest, without contact history) and fills the ``@NAME@``
placeholders of the template ``in.collapse`` next to this file; :func:`run` runs it
(``mpirun -np R liggghts`` on R > 1 ranks) and returns LIGGGHTS's own "Loop time" (the
time-stepping loop, its set-up excluded, as cipedem's is timed) and the whole process's wall
time; :func:`final_state` reads the positions, velocities and spins it dumped at the end.

The scene's model in LIGGGHTS's terms (``model hooke/stiffness tangential history
limitForce on``, walls ``fix wall/gran`` primitives of atom type 2): k_n, k_t as given,
gamman = 2 zeta sqrt(k_n/m_eff) (LIGGGHTS multiplies it by m_eff, so the dashpot is cipedem's
eta = 2 zeta sqrt(k_n m_eff)), m_eff = m/2 between grains (type 1-1) and m for a wall (1-2),
the same for the tangential dashpot with k_t; Coulomb friction mu on grains and walls.
Spheres of the disks' mass: a sphere's moment of inertia is 2/5 m r^2, a disk's 1/2 m r^2
(rolling differs a little; the issue's comparison is of the front and the kinetic energy).
"""
from __future__ import annotations

import math
import os
import re
import subprocess
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATE = os.path.join(HERE, "in.collapse")
#: the environment for LIGGGHTS's processes (None: this process's)
ENV = None


def executable():
    """LIGGGHTS's binary, or None when the peer is not installed."""
    for d in os.environ.get("PATH", "").split(os.pathsep) + ["/usr/bin"]:
        f = os.path.join(d, "liggghts")
        if os.path.isfile(f) and os.access(f, os.X_OK):
            return f
    return None


def write_data(path, x, d, density, box, z_half):
    """A ``read_data`` file of spheres of diameter d and density at the centres x (n, 2), z = 0;
    atom types 1 (grains) and 2 (the walls' type)."""
    (x0, x1), (y0, y1) = box
    n = len(x)
    with open(path, "w") as fh:
        fh.write(f"cipedem peer scene: {n} grains\n\n{n} atoms\n2 atom types\n\n")
        fh.write(f"{x0!r} {x1!r} xlo xhi\n{y0!r} {y1!r} ylo yhi\n{-z_half!r} {z_half!r} zlo zhi\n\nAtoms\n\n")
        for i in range(n):
            fh.write(f"{i + 1} 1 {d!r} {density!r} {x[i, 0]!r} {x[i, 1]!r} 0.0\n")


def build(case, x, d, mass, k_n, k_t, zeta, mu, dt, skin, steps, box, ranks, split=None, thermo=1000):
    """The case folder ``case``: data file and input; returns the input's path.

    ``box`` ((x0, x1), (y0, y1)) holds the walls x = x0, x = x1, y = y0.  On 2 ranks
    ``split`` is where the rank blocks meet (cipedem's: the median x at the start).  This
    LIGGGHTS has no ``balance`` command (not in the public 3.8 build), and its processor grid
    cuts its box into equal blocks, so the box is extended into the empty space left of the
    wall x = x0 (a wall primitive, not the box's side) until its middle is at ``split``.
    """
    os.makedirs(case, exist_ok=True)
    r = 0.5 * d
    density = mass / (4.0 / 3.0 * math.pi * r ** 3)
    (x0, x1), (y0, y1) = box
    x_lo = x0
    if ranks == 2 and split is not None:
        x_lo = min(x0, 2.0 * split - x1)
    elif ranks > 2:
        raise ValueError("LIGGGHTS peer: 1 or 2 ranks")
    write_data(os.path.join(case, "data.collapse"), x, d, density, ((x_lo, x1), (y0, y1)), r)

    def gamma(k, m_eff):
        return 2.0 * zeta * math.sqrt(k / m_eff)
    values = dict(PROCS=str(ranks), DATA="data.collapse", SKIN=repr(skin), KN=repr(k_n), KT=repr(k_t),
                  GN_PAIR=repr(gamma(k_n, 0.5 * mass)), GN_WALL=repr(gamma(k_n, mass)),
                  GT_PAIR=repr(gamma(k_t, 0.5 * mass)), GT_WALL=repr(gamma(k_t, mass)), MU=repr(mu),
                  DT=repr(dt), XMIN=repr(x0), XMAX=repr(x1), YMIN=repr(y0), THERMO=str(thermo),
                  STEPS=str(steps), DUMP="final.dump")
    with open(TEMPLATE) as fh:
        text = fh.read()
    for k, v in values.items():
        text = text.replace(f"@{k}@", v)
    if "@" in text:
        raise RuntimeError(f"unfilled placeholder in {TEMPLATE}: {re.findall('@[A-Z_]+@', text)}")
    path = os.path.join(case, "in.collapse")
    with open(path, "w") as fh:
        fh.write(text)
    return path


def run(case, ranks):
    """Run the case; returns (loop time LIGGGHTS reports, process wall time, its log)."""
    cmd = [executable(), "-in", "in.collapse", "-log", "log.liggghts", "-echo", "none"]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks)] + cmd
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=case, capture_output=True, text=True, env=ENV)
    wall = time.perf_counter() - t0
    if p.returncode != 0 or "Loop time of" not in p.stdout:
        raise RuntimeError(f"LIGGGHTS in {case} failed (exit {p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-2000:]}")
    loop = float(re.search(r"Loop time of ([0-9.eE+-]+) on", p.stdout).group(1))
    return loop, wall, p.stdout


def final_state(case):
    """Arrays of the final dump sorted by atom id: x (n, 2), v (n, 2), omega_z, r, m."""
    with open(os.path.join(case, "final.dump")) as fh:
        lines = fh.read().splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
    cols = lines[k].split()[2:]
    a = np.loadtxt(lines[k + 1:], ndmin=2)
    a = a[np.argsort(a[:, cols.index("id")])]
    c = {name: a[:, cols.index(name)] for name in cols}
    return dict(x=np.column_stack((c["x"], c["y"])), v=np.column_stack((c["vx"], c["vy"])),
                omega=c["omegaz"], r=c["radius"], m=c["mass"], z=c["z"], vz=c["vz"])


def kinetic_energy(state):
    """Translational plus rotational kinetic energy of the spheres (I = 2/5 m r^2)."""
    m, r = state["m"], state["r"]
    return float(np.sum(0.5 * m * np.sum(state["v"] ** 2, axis=1) + 0.5 * 0.4 * m * r ** 2 * state["omega"] ** 2))
