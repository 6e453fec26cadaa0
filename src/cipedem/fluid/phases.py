"""Phases and the mixture on one grid (docs/method.md §1): density function φ_I per phase,
ρ = Σ φ_I ρ_I, μ = Σ φ_I μ_I and the compressibility 1/K = Σ φ_I / (ρ_I C_I²) that the
C-CUP pressure equation (6) needs (K = ρ C² is the bulk modulus of eq. 5).

The liquid phase function is φ_l = (1 - φ_s) c with c the liquid fraction of the fluid part
of a cell (the interface gives it: the THINC fraction C or the level set's H_ε(ψ)), and
φ_g = 1 - φ_s - φ_l.  The solid's density and bulk modulus may vary from cell to cell: a
scene can hold solids of several densities, and the coupling's per-cell solid density is
the particles' mass over their occupied area (docs/method.md §3).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Phase:
    """One phase: density ``rho`` [kg/m³], dynamic viscosity ``mu`` [Pa s], sound speed ``c`` [m/s]."""
    rho: float
    mu: float
    c: float
    name: str = "phase"

    def __post_init__(self):
        if not (self.rho > 0 and self.c > 0):
            raise ValueError(f"{self.name}: rho and c must be > 0, got rho = {self.rho}, c = {self.c}")
        if not self.mu >= 0:
            raise ValueError(f"{self.name}: mu must be >= 0, got {self.mu}")

    @property
    def bulk_modulus(self) -> float:
        """K = ρ C² [Pa] (eq. 5)."""
        return self.rho * self.c ** 2


WATER = Phase(1000.0, 1.0e-3, 1500.0, "water")
AIR = Phase(1.2, 1.8e-5, 340.0, "air")
#: the solid phase of a fixed obstacle unless the scene gives its own
SOLID = Phase(1000.0, 1.0e-3, 1500.0, "solid")


class Mixture:
    """The mixture arrays on the local grid (ghosts included): φ_l, ρ, μ, 1/K, and the solid
    phase's per-cell density ``rho_s`` and bulk modulus ``K_s`` (set by whoever owns φ_s)."""

    def __init__(self, grid, liquid: Phase, gas: Phase, solid: Phase):
        shp = grid.shape_local
        self.liquid, self.gas, self.solid = liquid, gas, solid
        self.phi_l, self.rho, self.mu, self.kinv = (np.zeros(shp) for _ in range(4))
        self.rho_s = np.full(shp, solid.rho)
        self.K_s = np.full(shp, solid.bulk_modulus)
