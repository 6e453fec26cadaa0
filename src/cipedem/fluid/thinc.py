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
        self.solid = None   # the solid fraction field once a coupling carries the liquid with it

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
        if self.solid is not None:
            return self._advect_with_solid(u, v, dt)
        g, G = self.grid, self.grid.G
        box = (G, G + g.nyl, G, G + g.nxl)
        thinc_kernels.indicator(self.C.a, self._cc)
        order = (0, 1) if self.nstep % 2 == 0 else (1, 0)
        inflow = 0.0
        for axis in order:
            if self._open:   # what crosses the domain's sides in this sweep, as the sweep moves it
                inflow += self._boundary_flux(axis, u, v, dt, box)
            if axis == 0:
                thinc_kernels.sweep_x(self.C.a, u, self._cc, dt, g.dx, g.dy, self.beta, *box, self._tmp)
            else:
                thinc_kernels.sweep_y(self.C.a, v, self._cc, dt, g.dx, g.dy, self.beta, *box, self._tmp)
            self.C.interior[...] = self._tmp[g.interior]
            g.halo(self.C)
        thinc_kernels.clip01(self.C.a, *box)
        g.halo(self.C)
        self.nstep += 1
        return g.sum(inflow) * g.dx * g.dy if self._open else 0.0

    def _boundary_flux(self, axis, u, v, dt, box, weighted=False):
        """The liquid crossing the open sides in this sweep (``weighted``: by the upwind
        fluid fraction, the sweep with a solid)."""
        g = self.grid
        j0, j1, i0, i1 = box
        V = self.V.a if weighted else self.C.a
        if axis == 0:
            return thinc_kernels.boundary_flux(self.C.a, V, weighted, u, dt, g.dx, g.dy, self.beta, j0, j1, i0, i1,
                                               g.touches("left"), g.touches("right"))
        return thinc_kernels.boundary_flux(self.C.a.T, V.T, weighted, v.T, dt, g.dy, g.dx, self.beta, i0, i1, j0, j1,
                                           g.touches("bottom"), g.touches("top"))

    # ---------------------------------------------------- with a moving solid (coupling)
    def couple(self, phi_s):
        """Carry the liquid with a solid phase φ_s that the coupling redefines every step.

        The liquid volume fraction of each cell, L (φ_l = min(L, 1 - φ_s)), is the
        transported quantity (:func:`cipedem.kernels.thinc.sweep_with_solid`): it moves in
        flux form with the fluid part only, and C = L / (1 - φ_s) is recovered once φ_s was
        redefined (:meth:`rescale`), so no gas appears where a body leaves water and no
        liquid is made or lost by the redefinition.  Where the particles moved into a cell
        faster than the grid's fluxes moved its liquid out (L > 1 - φ_s; the deposit and the
        transport differ by the kernels' smoothing), the excess first goes to the neighbours
        with room; what none can take stays in L, held by the solid's cells until they open
        again (the body's wake), and is reported (``V_held``): the liquid volume ΣL is
        conserved to round-off except through the domain's sides."""
        g = self.grid
        self.solid = phi_s
        self.L = g.field("liquid_volume", loc="c", kind="scalar")
        self.V = g.field("fluid_fraction", loc="c", kind="scalar")
        self._L_tmp, self._V_tmp = np.zeros(g.shape_local), np.zeros(g.shape_local)
        self._V0 = np.zeros(g.shape_local)   # the fluid fraction at the step's start
        self._inside = (g.global_index >= 0).astype(float)
        self._started = False
        self.source = None                  # the coupling's divergence source (array) when it has one
        self._s_half = np.zeros(g.shape_local)
        self.held = 0.0   # liquid volume held in cells beyond their fluid part (m², global)
        self.moved = 0.0  # liquid volume moved to the free surface since the start (m², global)

    def _advect_with_solid(self, u, v, dt):
        g, G = self.grid, self.grid.G
        box = (G, G + g.nyl, G, G + g.nxl)
        self.V.a[...] = 1.0 - self.solid.a
        self._V0[...] = self.V.a
        if not self._started:
            self.L.a[...] = self.V.a * self.C.a
            self._started = True
        # the divergence the last projection left in the solid's cells, half per sweep
        if self.source is not None:
            np.multiply(self.source, 0.5, out=self._s_half)
        g.halo(self.L)
        thinc_kernels.indicator(self.C.a, self._cc)
        order = (0, 1) if self.nstep % 2 == 0 else (1, 0)
        inflow = 0.0
        for axis in order:
            if self._open:   # what crosses the domain's sides in this sweep, as the sweep moves it
                inflow += self._boundary_flux(axis, u, v, dt, box, weighted=True)
            if axis == 0:
                thinc_kernels.sweep_with_solid(self.C.a, self.L.a, self.V.a, self._V0, u, self._cc, self._s_half, dt,
                                               g.dx, g.dy, self.beta, *box, self._L_tmp, self._V_tmp)
            else:
                j0, j1, i0, i1 = box
                thinc_kernels.sweep_with_solid(self.C.a.T, self.L.a.T, self.V.a.T, self._V0.T, v.T, self._cc.T,
                                               self._s_half.T,
                                               dt, g.dy, g.dx, self.beta, i0, i1, j0, j1, self._L_tmp.T,
                                               self._V_tmp.T)
            self.L.interior[...] = self._L_tmp[g.interior]
            self.V.interior[...] = self._V_tmp[g.interior]
            # C of the transported fluid, for the next sweep's interface shape (L is kept)
            thinc_kernels.fraction_of_fluid(self.L.a, self.V.a, self.C.a, 1e-9, *box)
            g.halo(self.C, self.V, self.L)
        self.nstep += 1
        return g.sum(inflow) * g.dx * g.dy if self._open else 0.0

    def rescale(self, phi_s):
        """C = L / (1 - φ_s) on the new fluid part, once φ_s was redefined (33).

        The deposit and the grid's transport of the fluid part differ at O(Δx) in the mixed
        cells: where the solid left a cell faster than the fluid came in, the gap is filled
        with the neighbours' fluid (:func:`~cipedem.kernels.thinc.fill_opened`: a body's wake
        in water is water, not gas); where it came in faster than the liquid went out, the
        excess leaves the cell.  The balance of the two goes to (or comes from) the free
        surface's cells, so ΣL, the liquid volume, is conserved to round-off."""
        g, G = self.grid, self.grid.G
        box = (G, G + g.nyl, G, G + g.nxl)
        self._V_tmp[...] = self.V.a          # the fluid volume the sweeps transported
        self.V.a[...] = 1.0 - phi_s
        if not self._started:
            return
        g.halo(self.C)
        V_new = self.V.a * self._inside      # no room outside the domain
        added = thinc_kernels.fill_opened(self.L.a, V_new, self._V_tmp, self.C.a, *box)
        excess = thinc_kernels.excess_volume(self.L.a, self.V.a, *box)
        totals = g.sum(np.array([added, excess, thinc_kernels.surface_room(self.L.a, self.V.a, *box),
                                 thinc_kernels.surface_liquid(self.L.a, self.V.a, *box)]))
        added, excess, room, liquid = totals
        net = excess - added                 # > 0: the surface takes it; < 0: it gives
        self.moved += net * g.dx * g.dy
        if net > 0.0 and room > 0.0:
            thinc_kernels.move_excess_to_surface(self.L.a, self.V.a, min(1.0, net / room), *box)
        else:
            if net < 0.0 and liquid > 0.0:
                thinc_kernels.take_from_surface(self.L.a, self.V.a, min(1.0, -net / liquid), *box)
            thinc_kernels.move_excess_to_surface(self.L.a, self.V.a, 0.0, *box)   # clear the excess
        held = thinc_kernels.fraction_of_fluid(self.L.a, self.V.a, self.C.a, 1e-9, *box)
        self.held = g.sum(held) * g.dx * g.dy
        g.halo(self.C, self.L)

    def mixture(self, mix, phi_s):
        L, Gs, S = mix.liquid, mix.gas, mix.solid
        mixture_kernels.fraction_properties(self.C.a, phi_s, L.rho, Gs.rho, mix.rho_s, L.mu, Gs.mu, S.mu,
                                            L.bulk_modulus, Gs.bulk_modulus, mix.K_s,
                                            mix.phi_l, mix.rho, mix.mu, mix.kinv)

    def state(self):
        fields, scalars = {"liquid": self.C}, {"nstep": self.nstep}
        if self.solid is not None:
            fields["liquid_volume"] = self.L
            scalars["started"] = int(self._started)
            scalars["moved"] = self.moved
        return fields, scalars

    def restore(self, scalars):
        self.nstep = int(scalars["nstep"])
        if self.solid is not None:
            self._started = bool(scalars.get("started", 0))
            self.moved = float(scalars.get("moved", 0.0))

    def describe(self):
        return f"interface THINC/WLIC beta={self.beta}"

    def diagnostics(self):
        return {"V_held": self.held, "V_to_surface": self.moved} if self.solid is not None else {}
