"""The case scripts every test of tests/cases runs: one entry per scene variant.

Each entry says how to run the case briefly through its command line and what agreement
to expect.  ``tests/cases/test_ranks.py`` runs every entry on 1 and 2 ranks and compares the
last output record; ``tests/cases/test_restart.py`` checkpoints every entry mid-run,
restarts it and compares the end with the uninterrupted run.

To add a scene (the DEM cases ``cantilever``, ``granular_collapse``, ``block_impact`` and the
coupled ``elastic_plate``, once they run on the driver with the shared options ``--output``,
``--max-steps``, ``--checkpoint-interval``, ``--restart``), append a :class:`Case` to
:data:`CASES` (or to :data:`SLOW_CASES` if it takes more than a few seconds), with the
tolerances measured for it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Tuple

#: the pressure solver's tolerance for the rank comparisons (PETSc option)
TIGHT = ("-pressure_ksp_rtol", "1e-12", "-pressure_ksp_atol", "1e-30")
STILL = {"u": 1.0, "v": 1.0}


@dataclass(frozen=True)
class Case:
    """A brief run of ``cases/SCRIPT.py``.

    ``args``: its options for a short run (coarse ``--cells``, ``--max-steps``; the output
    interval so that the run writes a few records).  ``stem``: the files' name (default the
    script's).  ``ranks_rtol``: bound on the relative max difference of each field of the last
    record between 1 and 2 ranks (with :data:`TIGHT`; 0 means bitwise); particles are always
    compared bitwise; ``ranks_rtol_fields``: a field's own bound where it differs (the closed
    tank's p, whose level only the compressibility pins).  ``checkpoint_interval``: simulated
    time between checkpoints for the restart test (a checkpoint must fall mid-run);
    ``restart_rtol``: bound on the relative difference of a restart on 1 rank from a
    checkpoint written on 2 (0: bitwise).
    ``scales``: a floor for the denominator of the relative difference of a field whose
    values are round-off (the still tank's velocities: 1 m/s, where √(g h) is 2.4 m/s).
    ``uses_pressure``: whether the run solves the pressure (then :data:`TIGHT` is passed).
    ``particles``: how many particles the last record holds (so a bitwise comparison of
    them is not one of two empty sets).  ``particles_rtol``: bound on the relative max
    difference of the particles' real-valued fields between rank counts (0: bitwise; a
    coupled case's particles feel the fluid, whose pressure solve differs by round-off).
    The measured differences are in the docstrings of test_ranks.py and test_restart.py.
    """
    id: str
    script: str
    args: Tuple[str, ...]
    checkpoint_interval: float
    ranks_rtol: float = 0.0
    ranks_rtol_fields: Dict[str, float] = field(default_factory=dict)
    restart_rtol: float = 0.0
    stem: str = ""
    uses_pressure: bool = True
    scales: Dict[str, float] = field(default_factory=dict)
    particles: int = 0
    particles_rtol: float = 0.0

    @property
    def name(self):
        return self.stem or self.script

    def ranks_bound(self, name):
        return self.ranks_rtol_fields.get(name, self.ranks_rtol)


CASES = [
    Case("dam_break-thinc", "dam_break", ("--cells", "40", "--max-steps", "40", "--output-interval", "0.05"),
         checkpoint_interval=0.05, ranks_rtol=5e-11, restart_rtol=5e-11),
    Case("dam_break-levelset", "dam_break",
         ("--cells", "40", "--max-steps", "40", "--output-interval", "0.05", "--interface", "levelset"),
         checkpoint_interval=0.05, ranks_rtol=5e-11, restart_rtol=5e-11),
    Case("hydrostatic_tank", "hydrostatic_tank", ("--cells", "12", "--max-steps", "40", "--output-interval", "0.1"),
         checkpoint_interval=0.1, ranks_rtol=5e-11, ranks_rtol_fields={"p": 2e-9}, restart_rtol=5e-11, scales=STILL),
    Case("hydrostatic_tank-open", "hydrostatic_tank",
         ("--cells", "12", "--max-steps", "40", "--output-interval", "0.1", "--open-top"),
         checkpoint_interval=0.1, ranks_rtol=5e-11, restart_rtol=5e-11, scales=STILL),
    Case("tracer_swirl", "tracer_swirl", ("--cells", "32", "--max-steps", "40", "--output-interval", "0.1"),
         checkpoint_interval=0.2, uses_pressure=False, particles=701),
    # DEM cases: each driver step (the output interval) holds the EDEM's ~500 sub-steps
    Case("granular_collapse", "granular_collapse", ("--end-time", "0.04", "--output-interval", "0.01"),
         checkpoint_interval=0.03, uses_pressure=False, particles=2048),
    Case("block_impact", "block_impact", ("--end-time", "0.02", "--output-interval", "0.005"),
         checkpoint_interval=0.015, uses_pressure=False, particles=3450),
    # coupled: the U body falls onto the water (impact at t = 0.014 s, step ~6) and bends
    Case("concave_body-a", "concave_body", ("--variant", "a", "--cells", "40", "--max-steps", "40",
                                            "--output-interval", "0.02"),
         checkpoint_interval=0.05, ranks_rtol=5e-11, restart_rtol=5e-11, stem="concave_body_a", particles=144,
         particles_rtol=5e-11),
]

#: cases too slow for the default suite (marked slow: run with -m slow)
SLOW_CASES = [
    # coupled: the dam break onto the clamped plate, up to just after the water reaches it
    Case("concave_body-b", "concave_body", ("--variant", "b", "--cells", "40", "--max-steps", "40",
                                            "--output-interval", "0.02"),
         checkpoint_interval=0.05, ranks_rtol=5e-11, restart_rtol=5e-11, stem="concave_body_b", particles=144,
         particles_rtol=5e-11),
    # the grains fall into the hollow and hit the body near step 30
    Case("body_and_particles", "body_and_particles", ("--cells", "40", "--max-steps", "40", "--output-interval", "0.02"),
         checkpoint_interval=0.05, ranks_rtol=5e-11, restart_rtol=5e-11, particles=174, particles_rtol=5e-11),
    Case("elastic_plate", "elastic_plate", ("--cells", "60", "--end-time", "0.18", "--output-interval", "0.03"),
         checkpoint_interval=0.1, ranks_rtol=5e-11, restart_rtol=5e-11, particles=51, particles_rtol=5e-11),
]


def params():
    """The cases as pytest parameters (the slow ones marked)."""
    import pytest
    return [pytest.param(c, id=c.id) for c in CASES] + \
        [pytest.param(c, id=c.id, marks=pytest.mark.slow) for c in SLOW_CASES]
