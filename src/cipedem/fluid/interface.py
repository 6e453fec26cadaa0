"""The liquid–gas interface, behind one protocol (docs/method.md §1, eq. 3).

Two interfaces carry the liquid: THINC/WLIC (:mod:`.thinc`, the default), a conservative
volume fraction C of the fluid part of each cell, and the paper's CIP level set
(:mod:`.levelset`), a signed distance ψ with a smoothed Heaviside.  A scene chooses one by
its settings object (``Thinc(beta=3.5)`` or ``LevelSet(eps_cells=1.5, ...)``); the fluid
solver builds it on its grid and then talks to it only through :class:`LiquidInterface`:

``field``                  the field written to the output (``liquid`` C or ``levelset`` ψ)
``halo_fields()``          fields whose ghosts the advection needs
``set(psi, weight)``       initial state from a signed distance ψ (> 0 in the liquid)
``advect(u, v, uc, vc, dt, weight) -> float``
                           one advection step by the face velocities (u, v) or the centre
                           velocities (uc, vc); returns the liquid volume that entered the
                           domain through its sides
``mixture(mixture, phi_s)`` the liquid fraction c of the fluid part into the mixture arrays
``state()``, ``restore(scalars)``, ``describe()``, ``diagnostics()`` as for a stage

Measured on Zalesak's disk (shape error 100² / 200², plain-CIP baseline 0.11 / 0.054): THINC
0.053 / 0.030, level set 0.028 / 0.0097, both keeping the area; dam break 80², front RMS
with the gate shift: THINC 3.33 %, level set 3.58 %.  THINC is the default because it
conserves liquid locally (the level set's correction is a global shift, which inflates the
whole surface to pay for a lost drop or sheet) and gave the better front.
"""
from __future__ import annotations

from typing import Dict, Protocol, Tuple


class LiquidInterface(Protocol):
    name: str
    field: object

    def halo_fields(self) -> Tuple: ...

    def set(self, psi, weight) -> None: ...

    def advect(self, u, v, uc, vc, dt: float, weight) -> float: ...

    def mixture(self, mixture, phi_s) -> None: ...

    def state(self) -> Tuple[Dict, Dict]: ...

    def restore(self, scalars: Dict) -> None: ...

    def describe(self) -> str: ...

    def diagnostics(self) -> Dict: ...
