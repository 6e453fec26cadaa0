"""CIP-CUP multiphase fluid (docs/method.md §1): phases, interface (THINC or level set), advection,
explicit forces, pressure, the fluid stage."""
from .forces import NO_FORCING, BodyForce
from .levelset import LevelSet
from .phases import AIR, SOLID, WATER, Phase
from .pressure import PressureSettings
from .solver import FluidSolver, Limits, TimeStep
from .thinc import Thinc

__all__ = ["FluidSolver", "Phase", "WATER", "AIR", "SOLID", "Thinc", "LevelSet", "TimeStep", "Limits",
           "PressureSettings", "BodyForce", "NO_FORCING"]
