"""The case scripts every test of tests/cases runs: one entry per scene variant.

Each entry says how to run the case briefly through its command line and what agreement
to expect.  ``tests/cases/test_ranks.py`` runs every entry on 1 and 2 ranks and compares the
last output record (and the results the entry names): the one check of every scene on 1 and
2 ranks.  ``tests/cases/test_restart.py`` checkpoints every entry with a
``checkpoint_interval`` mid-run, restarts it and compares the end with the uninterrupted run.

To add a scene (the DEM cases ``cantilever``, ``granular_collapse``, ``block_impact`` and the
coupled ``elastic_plate``, once they run on the driver with the shared options ``--output``,
``--max-steps``, ``--checkpoint-interval``, ``--restart``), append a :class:`Case` to
:data:`CASES` (or to :data:`SLOW_CASES` if it takes more than a few seconds), with the
tolerances measured for it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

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
    ``particles_rtol_fields`` / ``particles_atol``: relative / absolute (SI units) bounds of
    named particle fields instead (the others then unchecked).  ``time_rtol``: bound on the
    end times' relative difference (default ``ranks_rtol``).  ``results_atol`` /
    ``results_rtol``: bounds on the differences of named results (the case's results JSON).
    ``checkpoint_interval`` None: the entry takes no part in the restart tests.
    The measured differences are in the docstrings of test_ranks.py and test_restart.py.
    """
    id: str
    script: str
    args: Tuple[str, ...]
    checkpoint_interval: Optional[float]
    ranks_rtol: float = 0.0
    ranks_rtol_fields: Dict[str, float] = field(default_factory=dict)
    restart_rtol: float = 0.0
    stem: str = ""
    uses_pressure: bool = True
    scales: Dict[str, float] = field(default_factory=dict)
    particles: int = 0
    particles_rtol: float = 0.0
    particles_rtol_fields: Dict[str, float] = field(default_factory=dict)
    particles_atol: Dict[str, float] = field(default_factory=dict)
    time_rtol: Optional[float] = None
    results_atol: Dict[str, float] = field(default_factory=dict)
    results_rtol: Dict[str, float] = field(default_factory=dict)

    @property
    def name(self):
        return self.stem or self.script

    def ranks_bound(self, name):
        return self.ranks_rtol_fields.get(name, self.ranks_rtol_fields.get("*", self.ranks_rtol))

    @property
    def particles_bitwise(self):
        """Whether the particles must agree bitwise on 1 and 2 ranks."""
        return not (self.particles_rtol or self.particles_rtol_fields or self.particles_atol)


#: particles in the last record of the scenes' brief runs below
PARTICLES_CANTILEVER = 1272
PARTICLES_S3_3 = {"a": 143, "b": 143}
PARTICLES_S3_4 = {"a": 560, "b": 560}
PARTICLES_S3_5 = {"a": 123, "b": 123}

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
    # the bonded-disk beam alone (its own fixed durations)
    Case("cantilever", "cantilever", (), checkpoint_interval=None, uses_pressure=False, particles=PARTICLES_CANTILEVER),
]

# ------------------------------------------------------------------ the paper's scenes 3.3-3.5
#: 3.3, the dam break against the elastic wall: 48 cells, 100 steps (the surge reaches the
#: wall at step 26, t = 0.038 s; step 100 is at 0.15 s, past the run-up): round-off
SLOW_CASES += [Case(f"dam_break_elastic_wall-{v}", "dam_break_elastic_wall",
                    ("--variant", v, "--cells", "48", "--max-steps", "100", "--output-interval", "0.01"),
                    checkpoint_interval=None, stem=f"dam_break_elastic_wall_{v}", ranks_rtol=5e-11,
                    particles=PARTICLES_S3_3[v], particles_rtol_fields={"x": 1e-12, "v": 1e-11})
               for v in ("a", "b")]

#: 3.4, the current against the upright wall, 30 steps at 120 cells: velocity scale of the
#: relative field differences (m/s: the inflow speed).  The bounds come from the scene's
#: sensitivity, not round-off: after 2 steps the two rank counts agree to 2e-12 (liquid) and
#: 7e-18 m (particles), then one interface cell's liquid fraction jumps by up to δC = 4e-4 on
#: one of them (a threshold of the liquid-volume bookkeeping around the solid, THINC's rescale,
#: turns the round-off into a step) and the rest follows.  What such a step can do: it moves a
#: liquid mass δm = ρ_l δC Δx² (4e-7 kg/m at Δx = 1 mm) against the wall's mass M = ρ_s T H
#: (0.12 kg/m), so over the run's t = 0.065 s at the inflow speed U the wall's particles can part
#: by δx = (δm/M) U t = 1.5e-8 m, its tilt by δx/H, its strain by δx/(Δx/2), the drift by
#: δm over the liquid's mass (2.4 kg/m), and a field by a few δC (relative to U for the
#: velocities).  Measured on two machines: 3.4a particles 2.3e-9 / 3.3e-9 m, liquid 3.8e-4 /
#: 2.7e-5, tip 4.2e-10 / 2.8e-9 m, tilt 8.6e-7 / 1.1e-5 deg; 3.4b particles 3.3e-10 / 1.2e-9 m,
#: tilt 1.5e-6 / 5.7e-6 deg (the second figures with the walls settled at the start).  With the
#: bonded wall's divergence source from the particles' own velocity (not the velocity without
#: the previous pressure) 3.4a 4.3e-10 m, tilt 1.4e-6 deg, 3.4b 1.53e-8 m, liquid 2.5e-4: b
#: reached one step's δx, so the bound counts a step in each of the two interface cells where
#: the free surface meets the wall, upstream and downstream of it (2 δm).
U_34 = 0.07
_DC, _DX, _T_RUN = 4e-4, 1e-3, 0.065
_DXP = 2 * 1000.0 * _DC * _DX ** 2 / (1000.0 * 0.008 * 0.015) * U_34 * _T_RUN   # 3.0e-8 m
SLOW_CASES += [Case(f"flow_upright_wall-{v}", "flow_upright_wall",
                    ("--variant", v, "--cells", "120", "--max-steps", "30", "--output-interval", "0.01"),
                    checkpoint_interval=None, stem=f"flow_upright_wall_{v}", ranks_rtol=2.5 * _DC,
                    scales={"u": U_34, "v": U_34}, particles=PARTICLES_S3_4[v],
                    particles_atol={"x": _DXP},
                    results_atol={"tip_displacement_max": _DXP, "tilt_max_deg": math.degrees(_DXP / 0.015),
                                  "peak_strain": _DXP / (0.5 * _DX),
                                  "drift_end": 1000.0 * _DC * _DX ** 2 / (1000.0 * 0.12 * 0.020)})
               for v in ("a", "b")]

#: 3.5, the current past the inclined plate, 30 steps at 120 cells: the two rank counts part
#: by 3.4's threshold, less.  Measured (fields relative to their largest value): a: t 4.0e-9,
#: fields 5.1e-8 (v), particles 1.1e-11 m, strain 4.8e-9; b: t 4.3e-9, fields 3.6e-7 (v),
#: particles 4.3e-11 m, strain 3.0e-8 (before, b to round-off and a by 8.8e-8 in t, 1.14e-9 m,
#: strain 1.1e-6: which of the two crosses the threshold moves with the machine)
RANKS_S3_5_FIELDS = 1e-6
CASES += [Case(f"flow_inclined_plate-{v}", "flow_inclined_plate", ("--variant", v, "--cells", "120", "--max-steps", "30"),
               checkpoint_interval=None, stem=f"flow_inclined_plate_{v}", ranks_rtol=RANKS_S3_5_FIELDS,
               time_rtol=2e-7, particles=PARTICLES_S3_5[v], particles_atol={"x": 3e-9},
               results_rtol={"peak_strain": 3e-6})
          for v in ("a", "b")]


def params(restart=False):
    """The cases as pytest parameters (the slow ones marked); ``restart``: only those with a
    checkpoint interval."""
    import pytest
    keep = (lambda c: c.checkpoint_interval is not None) if restart else (lambda c: True)
    return [pytest.param(c, id=c.id) for c in CASES if keep(c)] + \
        [pytest.param(c, id=c.id, marks=pytest.mark.slow) for c in SLOW_CASES if keep(c)]
