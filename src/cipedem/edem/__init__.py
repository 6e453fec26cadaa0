"""EDEM solids (docs/method.md §2): materials, bodies (packings and supports), the DEM stage.

Modules by what they compute: :mod:`.materials` (E, nu -> springs, restitution, the pair
table), :mod:`.bodies` (packings, clamp / pin / hinge), :mod:`.timestep` (sub-step rules per
body), :mod:`.neighbours` (pair lists, ghosts, migration, leavers), :mod:`.forces` (contact
and pore springs, walls), :mod:`.integration` (eqs. 22-30, supports, hinge groups),
:mod:`.solver` (:class:`DEMSolver`, the stage) and :mod:`.sensors` (particle probes).
"""
from .bodies import Body
from .materials import Material, damping_ratio_for_restitution, restitution
from .sensors import ParticleProbe
from .solver import DEMSolver

__all__ = ["Body", "DEMSolver", "Material", "ParticleProbe", "restitution", "damping_ratio_for_restitution"]
