"""Conservative liquid volume fraction transported by THINC (:mod:`cipedem.kernels.thinc`).

C is the liquid fraction of the fluid part of each cell (φ_l = (1 - φ_s) C), moved in flux
form by the MAC face velocities, so the liquid volume is conserved to round-off and locally
(no global shift).  The choice between this and the level set was made by measurement
(:mod:`cipedem.fluid.interface`, tests/fluid/test_zalesak.py, the dam break).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import levelset as levelset_kernels
from ..kernels import mixture as mixture_kernels
from ..kernels import thinc as thinc_kernels
from ..parallel import boundary


@dataclass(frozen=True)
class Thinc:
    """Settings of the THINC/WLIC interface: sharpness ``beta`` (about three cells)."""
    beta: float = 3.5

    def __post_init__(self):
        if not self.beta > 0:
            raise ValueError(f"Thinc: beta must be > 0, got {self.beta}")

    def build(self, grid, rules=None) -> "ThincInterface":
        return ThincInterface(grid, self, rules)


class ThincInterface:
    """THINC-transported liquid fraction C (field kind 'liquid') on one grid."""

    name = "thinc"

    def __init__(self, grid, settings: Thinc, rules=None):
        self.grid, self.beta = grid, float(settings.beta)
        self.field = self.C = grid.field("liquid", loc="c", kind="liquid", rules=rules)
        self._cc = np.zeros(grid.shape_local)
        self._tmp = np.zeros(grid.shape_local)
        # the sweep order alternates every step (x then y, y then x): state for a restart
        self.nstep = 0
        self._sides = np.array([grid.touches(s) for s in ("left", "right", "bottom", "top")])
        # liquid crosses only open, inflow and outflow sides
        self._open = any(isinstance(side, (boundary.Open, boundary.Inflow, boundary.Outflow))
                         for side in grid.sides.values())

    @property
    def a(self):
        return self.C.a

    def halo_fields(self):
        return (self.C,)

    def set(self, psi, weight=None, fraction=None):
        """C from ``fraction`` if given, else the linear-interface estimate from ψ (exact for a
        grid-aligned straight surface)."""
        if fraction is None:
            fraction = np.zeros(self.grid.shape_local)
            levelset_kernels.fraction_from_levelset(psi, self.grid.dx, self.grid.dy, fraction)
        self.C.a[...] = fraction
        # an inflow side gives the ghosts its own fraction (the 'value' rule), not 2 C_b - C
        self.grid.halo(self.C)

    def boundary_inflow(self, u, v, dt):
        """Net liquid volume entering the domain through its boundary over Δt (global sum)."""
        g = self.grid
        return g.sum(thinc_kernels.boundary_inflow(self.C.a, u, v, dt, g.dx, g.dy, g.G, g.nyl, g.nxl,
                                                   self._sides))

    def advect(self, u, v, uc, vc, dt, weight=None):
        """One split THINC step with face velocities u ('x') and v ('y'); C halo'd on return.
        Returns the liquid volume that entered through the domain's sides (0 if all are walls)."""
        inflow = self.boundary_inflow(u, v, dt) if self._open else 0.0
        g, G = self.grid, self.grid.G
        box = (G, G + g.nyl, G, G + g.nxl)
        thinc_kernels.indicator(self.C.a, self._cc)
        order = (0, 1) if self.nstep % 2 == 0 else (1, 0)
        for axis in order:
            if axis == 0:
                thinc_kernels.sweep_x(self.C.a, u, self._cc, dt, g.dx, g.dy, self.beta, *box, self._tmp)
            else:
                thinc_kernels.sweep_y(self.C.a, v, self._cc, dt, g.dx, g.dy, self.beta, *box, self._tmp)
            self.C.interior[...] = self._tmp[g.interior]
            g.halo(self.C)
        thinc_kernels.clip01(self.C.a, *box)
        g.halo(self.C)
        self.nstep += 1
        return inflow

    def mixture(self, mix, phi_s):
        L, Gs, S = mix.liquid, mix.gas, mix.solid
        mixture_kernels.fraction_properties(self.C.a, phi_s, L.rho, Gs.rho, mix.rho_s, L.mu, Gs.mu, S.mu,
                                            L.bulk_modulus, Gs.bulk_modulus, mix.K_s,
                                            mix.phi_l, mix.rho, mix.mu, mix.kinv)

    def state(self):
        return {"liquid": self.C}, {"nstep": self.nstep}

    def restore(self, scalars):
        self.nstep = int(scalars["nstep"])

    def describe(self):
        return f"interface THINC/WLIC beta={self.beta}"

    def diagnostics(self):
        return {}
