"""interFoam (OpenFOAM v1912, Debian's ``openfoam``; ``bash run/setup_peers.sh``) on cipedem's dam break.

:func:`build` copies the template ``damBreak/`` next to this file into a case folder and fills
its ``@NAME@`` placeholders (grid N x N x 1, end time, ranks, the fluids of
:mod:`cipedem.fluid.phases`), then runs blockMesh, setFields and (ranks > 1) decomposePar.
:func:`run` times interFoam alone (``mpirun -np R interFoam -parallel`` on R > 1 ranks).
:func:`front` reads the floor row of alpha.water that the case's ``floor`` function object
writes every 0.01 s and finds the surge front as cipedem's :class:`cipedem.sensors.SurgeFront`
does: the foremost wet-to-dry crossing of alpha = 1/2 along the bottom row of cell centres,
linear between centres, the far wall if the row is wet to its end.

Settings (the damBreak tutorial's, with cipedem's scene): MULES (2 alpha correctors, cAlpha 1),
PIMPLE with 3 pressure correctors and no momentum predictor, PCG + DIC for p_rgh (1e-7,
relTol 0.05; final 0), Euler in time, linearUpwind for U and vanLeer for alpha; adjustable
Δt with maxCo = maxAlphaCo = 0.5; no-slip walls, an open top (totalPressure p0 = 0,
pressureInletOutletVelocity, inletOutlet for alpha); laminar; no surface tension.
"""
from __future__ import annotations

import glob
import os
import shutil
import subprocess
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATE = os.path.join(HERE, "damBreak")
#: the environment for OpenFOAM's processes (None: this process's); a caller that has
#: initialised MPI itself passes the environment from before that
ENV = None
BASHRC_CANDIDATES = ("/usr/share/openfoam/etc/bashrc",) + tuple(sorted(glob.glob("/usr/lib/openfoam/openfoam*/etc/bashrc")))


def bashrc():
    """OpenFOAM's environment file, or None when the peer is not installed."""
    for f in BASHRC_CANDIDATES:
        if os.path.isfile(f):
            return f
    return None


def _sh(case, command, log):
    """Run ``command`` in OpenFOAM's environment inside ``case``; its output goes to ``log``.
    Returns the wall seconds of ``command`` alone (sourcing OpenFOAM's bashrc, ~0.1 s, is
    set-up like cipedem's ``source run/env.sh`` and not counted)."""
    rc = bashrc()
    if rc is None:
        raise RuntimeError("OpenFOAM is not installed: run `bash run/setup_peers.sh`")
    env = dict(ENV if ENV is not None else os.environ)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    # OpenFOAM's bashrc returns non-zero for optional parts it does not find: ignore that.
    clock = os.path.join(case, ".clock")
    script = (f"source {rc} >/dev/null 2>&1 || true; cd '{case}' && t0=$EPOCHREALTIME && {command} && "
              f"echo $t0 $EPOCHREALTIME > '{clock}'")
    with open(os.path.join(case, log), "w") as fh:
        p = subprocess.run(["bash", "-c", script], stdout=fh, stderr=subprocess.STDOUT, env=env)
    if p.returncode != 0:
        with open(os.path.join(case, log)) as fh:
            tail = fh.read()[-3000:]
        raise RuntimeError(f"`{command}` failed in {case} (exit {p.returncode}):\n{tail}")
    with open(clock) as fh:
        t0, t1 = (float(v) for v in fh.read().split())
    return t1 - t0


def build(case, n, ranks, a, end_time, water, air, g, layout=None):
    """Fill the template into folder ``case`` (replaced if present) and prepare the mesh and
    the initial column; returns the preparation time (s), which :func:`run` does not include.
    ``layout``: ranks along (x, y) for decomposePar's ``simple`` method (default (1, ranks),
    the layout PETSc's DMDA gives cipedem on a square grid)."""
    px, py = layout or (1, ranks)
    if px * py != ranks:
        raise ValueError(f"layout {layout} does not hold {ranks} ranks")
    if os.path.exists(case):
        shutil.rmtree(case)
    shutil.copytree(TEMPLATE, case)
    L = 4 * a
    dx = L / n
    values = {"N": n, "L": repr(L), "DZ": repr(dx), "YC": repr(0.5 * dx), "ZC": repr(0.5 * dx),
              "A": repr(a), "H": repr(2 * a), "END": repr(end_time), "NPROC": ranks, "PX": px, "PY": py,
              # a first Δt well below the Courant limit; interFoam adapts it from there
              "DT0": repr(0.05 * dx), "G": repr(g),
              "RHO_W": repr(water.rho), "NU_W": repr(water.mu / water.rho),
              "RHO_A": repr(air.rho), "NU_A": repr(air.mu / air.rho)}
    for path in glob.glob(os.path.join(case, "*", "*")):
        with open(path) as fh:
            text = fh.read()
        for k, v in values.items():
            text = text.replace(f"@{k}@", str(v))
        if "@" in text.replace("@NAME@", ""):
            raise RuntimeError(f"unfilled placeholder in {path}")
        with open(path, "w") as fh:
            fh.write(text)
    t0 = time.perf_counter()
    _sh(case, "blockMesh", "log.blockMesh")
    _sh(case, "setFields", "log.setFields")
    if ranks > 1:
        _sh(case, "decomposePar -force", "log.decomposePar")
    return time.perf_counter() - t0


def run(case, ranks):
    """Run interFoam (the whole solver process, mesh reading included); returns wall seconds."""
    cmd = "interFoam" if ranks == 1 else f"mpirun --oversubscribe -np {ranks} interFoam -parallel"
    wall = _sh(case, cmd, "log.interFoam")
    with open(os.path.join(case, "log.interFoam")) as fh:
        log = fh.read()
    if "End" not in log.splitlines()[-5:] and "\nEnd\n" not in log:
        raise RuntimeError(f"interFoam did not reach the end time in {case}")
    return wall


def front(case, n, a):
    """(t, x_front) from the floor samples; t = 0 is the initial column (x = a)."""
    L = 4 * a
    dx = L / n
    xc = (np.arange(n) + 0.5) * dx
    ts, xs = [0.0], [a]
    for d in glob.glob(os.path.join(case, "postProcessing", "floor", "*")):
        try:
            t = float(os.path.basename(d))
        except ValueError:
            continue
        files = glob.glob(os.path.join(d, "row*alpha.water*.xy"))
        if not files:
            continue
        data = np.loadtxt(files[0])
        if data.ndim != 2 or data.shape[0] == 0:
            continue
        # lineCell gives cell-centre points (and possibly face points): keep the centres
        x, alpha = data[:, 0], data[:, 1]
        idx = np.clip(np.rint(x / dx - 0.5).astype(int), 0, n - 1)
        keep = np.abs(x - xc[idx]) < 1e-6 * dx
        row = np.full(n, np.nan)
        row[idx[keep]] = alpha[keep]
        if np.isnan(row).any():
            raise RuntimeError(f"{files[0]}: the floor samples miss {int(np.isnan(row).sum())} cell centres")
        level = row - 0.5
        wet = np.nonzero(level > 0)[0]
        if wet.size == 0:
            x_front = 0.0
        else:
            # the foremost wet cell whose right neighbour is dry (or the far wall)
            i = wet[-1]
            x_front = L if i == n - 1 else xc[i] + level[i] / (level[i] - level[i + 1]) * dx
        ts.append(t)
        xs.append(x_front)
    order = np.argsort(ts)
    return np.asarray(ts)[order], np.asarray(xs)[order]


def steps(case):
    """Number of time steps interFoam took (from its log)."""
    with open(os.path.join(case, "log.interFoam")) as fh:
        return sum(1 for line in fh if line.startswith("Time = "))
