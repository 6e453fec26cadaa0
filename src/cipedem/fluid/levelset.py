"""Liquid–gas interface: CIP-advected level set, reinitialisation and volume correction.

The interface is the zero level of a signed distance ψ (> 0 in liquid), advected by CIP with
its gradient (:mod:`cipedem.fluid.advection`), as in the paper.  The liquid phase function
is φ_l = (1 - φ_s) H_ε(ψ) with the smoothed Heaviside (ε = ``eps_cells`` Δx).

Conservation: a level set alone loses liquid where the interface is under-resolved, so
after advection and reinitialisation the level set is shifted by the uniform δ that restores
the liquid volume, Σ (1 - φ_s) H_ε(ψ + δ) ΔV = V_0 (a global level-set mass correction,
cf. Sussman & Fatemi 1999; Newton on δ, one global sum per iteration).  The measured effect
on Zalesak's disk is in tests/fluid/test_zalesak.py and the issue report.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kernels import levelset as levelset_kernels
from .advection import CIPField, advect, correct_gradients, remember


@dataclass(frozen=True)
class LevelSet:
    """Settings of the paper's level-set interface: smoothing half-width ``eps_cells`` (cells),
    ``reinit_iters`` reinitialisation sweeps every ``reinit_every`` steps, and the
    volume-preserving shift ``mass_correction``."""
    eps_cells: float = 1.5
    reinit_iters: int = 0
    reinit_every: int = 1
    mass_correction: bool = True

    def __post_init__(self):
        if not self.eps_cells > 0:
            raise ValueError(f"LevelSet: eps_cells must be > 0, got {self.eps_cells}")
        if self.reinit_iters < 0:
            raise ValueError(f"LevelSet: reinit_iters must be >= 0, got {self.reinit_iters}")
        if self.reinit_every < 1:
            raise ValueError(f"LevelSet: reinit_every must be >= 1, got {self.reinit_every}")

    def build(self, grid, rules=None) -> "LevelSetInterface":
        return LevelSetInterface(grid, self, rules)


class LevelSetInterface:
    """Level set ψ with gradients on one grid; reinitialisation and volume correction."""

    name = "levelset"

    def __init__(self, grid, settings: LevelSet, rules=None):
        self.grid = grid
        self.psi = CIPField(grid, "levelset", loc="c", kind="levelset", rules=rules)
        self.field = self.psi.f
        self.eps = settings.eps_cells * min(grid.dx, grid.dy)
        self.reinit_iters, self.reinit_every = int(settings.reinit_iters), int(settings.reinit_every)
        self.mass_correction = bool(settings.mass_correction)
        self._psi0 = np.zeros_like(self.psi.f.a)
        self._psi_n = np.zeros_like(self.psi.f.a)
        self._tmp = np.zeros_like(self.psi.f.a)
        self.target_volume = None
        self.last_shift = 0.0
        self.nstep = 0

    @property
    def a(self):
        return self.psi.f.a

    def set(self, psi_values, weight, fraction=None):
        """Initial ψ on the local array (ghosts included); fixes the target liquid volume
        (``fraction`` is for the fraction interfaces and is not used here)."""
        self.psi.f.a[...] = psi_values
        self.grid.halo(self.psi.f)
        self.psi.init_gradients()
        self.grid.halo(self.psi.fx, self.psi.fy)
        self.target_volume = self.volume(weight)

    def volume(self, weight, shift=0.0):
        G, g = self.grid.G, self.grid
        v, _ = levelset_kernels.shifted_volume(self.psi.f.a, weight, shift, self.eps, G, G + g.nyl, G, G + g.nxl)
        return g.sum(v)

    def advect_psi(self, uc, vc, dt):
        """CIP advection of ψ by the centre velocity (ghosts of ψ, ψx, ψy, uc, vc filled)."""
        advect(self.psi, uc, vc, dt)

    def reinitialize(self, n_iter=None):
        """``n_iter`` sweeps of the reinitialisation equation; ψ's gradients follow the change."""
        g, G = self.grid, self.grid.G
        n_iter = self.reinit_iters if n_iter is None else n_iter
        f = self.psi.f
        if n_iter == 0:
            return
        g.halo(f)
        self._psi0[...] = f.a
        remember(self.psi)
        dtau = 0.5 * min(g.dx, g.dy)
        box = (G, G + g.nyl, G, G + g.nxl)
        for _ in range(n_iter):   # TVD-RK2 (Heun) with ENO2 differences
            self._psi_n[...] = f.a
            levelset_kernels.reinit_step_eno2(f.a, self._psi0, g.dx, g.dy, dtau, *box, self._tmp)
            f.interior[...] = self._tmp[g.interior]
            g.halo(f)
            levelset_kernels.reinit_step_eno2(f.a, self._psi0, g.dx, g.dy, dtau, *box, self._tmp)
            f.interior[...] = 0.5 * (self._psi_n[g.interior] + self._tmp[g.interior])
            g.halo(f)
        correct_gradients(self.psi)

    def correct_volume(self, weight, newton=3):
        """Shift ψ by the uniform δ that restores the target liquid volume; returns δ."""
        if not self.mass_correction or self.target_volume is None:
            return 0.0
        g, G = self.grid, self.grid.G
        box = (G, G + g.nyl, G, G + g.nxl)
        delta = 0.0
        for _ in range(newton):
            v, dv = levelset_kernels.shifted_volume(self.psi.f.a, weight, delta, self.eps, *box)
            v, dv = g.sum(np.array([v, dv]))
            if dv <= 0.0:
                break
            step = (self.target_volume - v) / dv
            delta += step
            if abs(step) < 1e-12 * self.eps:
                break
        # shift every local node, ghosts too, so no halo is needed
        self.psi.f.a += delta
        self.last_shift = delta
        return delta

    def step(self, uc, vc, dt, weight):
        """Advection, reinitialisation (every ``reinit_every`` steps) and volume correction."""
        self.advect_psi(uc, vc, dt)
        self.nstep += 1
        if self.reinit_iters and self.nstep % self.reinit_every == 0:
            self.reinitialize()
        else:
            self.grid.halo(self.psi.f)
        self.correct_volume(weight)

    # ---------------------------------------------- LiquidInterface (cipedem.fluid.interface)
    def halo_fields(self):
        return self.psi.fields()

    def advect(self, u, v, uc, vc, dt, weight):
        """ψ by the centre velocity, reinitialisation and volume correction; no liquid is
        counted in through open sides (the level set's correction keeps the start volume)."""
        self.step(uc, vc, dt, weight)
        return 0.0

    def mixture(self, mix, phi_s):
        L, Gs, S = mix.liquid, mix.gas, mix.solid
        levelset_kernels.phase_properties(self.psi.f.a, phi_s, self.eps, L.rho, Gs.rho, mix.rho_s, L.mu, Gs.mu,
                                          S.mu, L.bulk_modulus, Gs.bulk_modulus, mix.K_s,
                                          mix.phi_l, mix.rho, mix.mu, mix.kinv)

    def state(self):
        f = self.psi
        return ({"levelset": f.f, "levelset_x": f.fx, "levelset_y": f.fy},
                {"nstep": self.nstep, "target_volume": self.target_volume, "last_shift": self.last_shift})

    def restore(self, scalars):
        self.nstep = int(scalars["nstep"])
        self.target_volume = float(scalars["target_volume"])
        self.last_shift = float(scalars["last_shift"])

    def describe(self):
        return (f"interface level set eps={self.eps:.3g} m, reinit {self.reinit_iters} sweeps/"
                f"{self.reinit_every} steps, mass correction {'on' if self.mass_correction else 'off'}")

    def diagnostics(self):
        return {"ls_shift": self.last_shift}
