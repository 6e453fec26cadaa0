"""EDEM solids (DESIGN.md §2.2): materials, bodies (packings), the DEM stage."""
from .bodies import Body
from .dem import DEMSolver
from .materials import Material, damping_ratio_for_restitution, restitution

__all__ = ["Body", "DEMSolver", "Material", "restitution", "damping_ratio_for_restitution"]
