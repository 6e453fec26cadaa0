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
tolerances derived for it (the pressure solve's tolerance over the run's steps, or, where
the rank counts part by threshold events, the scene's measured sensitivity: ``sensitivity``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

#: the pressure solver's tolerance for the rank comparisons (PETSc option)
TIGHT = ("-pressure_ksp_rtol", "1e-12", "-pressure_ksp_atol", "1e-30")
RTOL_TIGHT = float(TIGHT[1])
#: a brief run's round-off bound between rank counts: each step's pressure solve stops within
#: RTOL_TIGHT of the exact solution, by a different iterate on each rank count (the multigrid's
#: SSOR smoothing works on each rank's block), and the fields and particles carry it on: at most RTOL_TIGHT a step, added up
#: over the run's steps, relative to the quantity's scale.  The brief runs of 40 steps: 4e-11
#: (measured up to 1.1e-11, test_ranks.py; the grains' spins in body_and_particles 2.1e-11)
ROUNDOFF_40 = 40 * RTOL_TIGHT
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
    ``sensitivity``: pressure tolerances (``-pressure_ksp_rtol``) of further runs on 1 rank, a
    scene whose rank counts part by threshold events rather than round-off: every bound of the
    entry is then :data:`SENSITIVITY_FACTOR` times the largest difference those runs make
    against the 1-rank run at :data:`TIGHT` (the scene's sensitivity to a perturbation of the
    pressure solve, measured in the test, on the machine it runs on), over the time, every
    field, the ``sensitive_particles`` fields (absolute, by id) and the ``sensitive_results``
    (absolute); the fixed bounds above are then unused.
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
    sensitivity: Tuple[str, ...] = ()
    sensitive_particles: Tuple[str, ...] = ()
    sensitive_results: Tuple[str, ...] = ()

    @property
    def name(self):
        return self.stem or self.script

    def ranks_bound(self, name):
        return self.ranks_rtol_fields.get(name, self.ranks_rtol_fields.get("*", self.ranks_rtol))

    @property
    def particles_bitwise(self):
        """Whether the particles must agree bitwise on 1 and 2 ranks."""
        return not (self.particles_rtol or self.particles_rtol_fields or self.particles_atol or self.sensitivity)


#: particles in the last record of the scenes' brief runs below
PARTICLES_CANTILEVER = 1272
PARTICLES_S3_3 = {"a": 143, "b": 143}
PARTICLES_S3_4 = {"a": 560, "b": 560}
PARTICLES_S3_5 = {"a": 123, "b": 123}

CASES = [
    Case("dam_break-thinc", "dam_break", ("--cells", "40", "--max-steps", "40", "--output-interval", "0.05"),
         checkpoint_interval=0.05, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11),
    Case("dam_break-levelset", "dam_break",
         ("--cells", "40", "--max-steps", "40", "--output-interval", "0.05", "--interface", "levelset"),
         checkpoint_interval=0.05, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11),
    Case("hydrostatic_tank", "hydrostatic_tank", ("--cells", "12", "--max-steps", "40", "--output-interval", "0.1"),
         checkpoint_interval=0.1, ranks_rtol=ROUNDOFF_40, ranks_rtol_fields={"p": 2e-9}, restart_rtol=5e-11, scales=STILL),
    Case("hydrostatic_tank-open", "hydrostatic_tank",
         ("--cells", "12", "--max-steps", "40", "--output-interval", "0.1", "--open-top"),
         checkpoint_interval=0.1, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11, scales=STILL),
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
         checkpoint_interval=0.05, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11, stem="concave_body_a", particles=144,
         particles_rtol=ROUNDOFF_40),
]

#: cases too slow for the default suite (marked slow: run with -m slow)
SLOW_CASES = [
    # coupled: the dam break onto the clamped plate, up to just after the water reaches it
    Case("concave_body-b", "concave_body", ("--variant", "b", "--cells", "40", "--max-steps", "40",
                                            "--output-interval", "0.02"),
         checkpoint_interval=0.05, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11, stem="concave_body_b", particles=144,
         particles_rtol=ROUNDOFF_40),
    # the grains fall into the hollow and hit the body near step 30
    Case("body_and_particles", "body_and_particles", ("--cells", "40", "--max-steps", "40", "--output-interval", "0.02"),
         checkpoint_interval=0.05, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11, particles=174, particles_rtol=ROUNDOFF_40),
    # 86 steps to 0.18 s: the round-off bound over them
    Case("elastic_plate", "elastic_plate", ("--cells", "60", "--end-time", "0.18", "--output-interval", "0.03"),
         checkpoint_interval=0.1, ranks_rtol=86 * RTOL_TIGHT, restart_rtol=5e-11, particles=51,
         particles_rtol=86 * RTOL_TIGHT),
    # the bonded-disk beam alone (its own fixed durations)
    Case("cantilever", "cantilever", (), checkpoint_interval=None, uses_pressure=False, particles=PARTICLES_CANTILEVER),
]

# ------------------------------------------------------------------ the paper's scenes 3.3-3.5
#: 3.3, the dam break against the elastic wall: 48 cells, 100 steps (the surge reaches the
#: wall at step 26, t = 0.038 s; step 100 is at 0.15 s, past the run-up): round-off, RTOL_TIGHT
#: over 100 steps for the fields and the disks' velocities (1e-10; measured up to 3.4e-12 and
#: 6.2e-13: 30 and 160 times below, the solves stopping below their tolerance); the disks'
#: positions relative to their largest, max |x|, of which the wall's displacement by step 100
#: (its bow, about a millimetre) is a small part: 1e-12, not derived (measured 2.4e-15)
SLOW_CASES += [Case(f"dam_break_elastic_wall-{v}", "dam_break_elastic_wall",
                    ("--variant", v, "--cells", "48", "--max-steps", "100", "--output-interval", "0.01"),
                    checkpoint_interval=None, stem=f"dam_break_elastic_wall_{v}", ranks_rtol=100 * RTOL_TIGHT,
                    particles=PARTICLES_S3_3[v], particles_rtol_fields={"x": 1e-12, "v": 100 * RTOL_TIGHT})
               for v in ("a", "b")]

#: 3.4 and 3.5, the currents against the upright wall and past the inclined plate, 30 steps at
#: 120 cells: the rank counts do not part by round-off.  They agree to 1e-12 for the first
#: steps, then an interface cell's liquid fraction steps on one of them: a threshold of the
#: liquid-volume bookkeeping around the solid (an interface cell is one with 0.01 < L/V < 0.99,
#: and only those take the displaced liquid, cipedem.kernels.thinc) turns a difference of
#: round-off into a step of a share of the liquid a step displaces, and the rest follows.  Such
#: a step's size does not depend on the perturbation that pushed the cell across, so no
#: multiple of the solver tolerance bounds it; the scene's sensitivity to a perturbation of the
#: pressure solve does.  The two rank counts each solve to rtol 1e-12 (TIGHT), a per-step
#: perturbation of that size; the test runs the entry on 1 rank also at rtol 1e-11 and 1e-10
#: (perturbations 10 and 100 times as large, which cross thresholds the same way) and bounds
#: every difference of the rank counts by SENSITIVITY_FACTOR times the larger of those runs'
#: differences from the rtol 1e-12 run: the factor allows for other cells crossing on the
#: other rank count.  Measured on this machine (rank counts / the larger perturbed response):
#: 3.4a fields 3.2e-6 / 2.5e-5, particles 4.3e-10 / 3.7e-9 m, tilt 1.4e-6 / 1.3e-5 deg; 3.4b
#: fields 2.8e-4 / 2.9e-4, particles 1.5e-8 / 1.6e-8 m, tilt 4.7e-5 / 4.9e-5 deg; 3.5a fields
#: 6.5e-7 / 6.0e-7, particles 3.7e-11 / 3.4e-11 m, peak strain 3.8e-9 / 1.7e-9; 3.5b fields
#: 4.0e-7 / 4.0e-7, particles 3.0e-11 / 2.7e-11 m, peak strain 2.4e-9 / 1.9e-8: the rank
#: count's difference 0.1 to 2.2 times the larger response, so the bounds sit 4.5 to 135 times
#: above the measured (the test prints each).  A fixed bound failed on another machine when
#: the threshold step fell elsewhere (3.4's tilt 3.3e-6 deg against 1.2e-6).
SENSITIVITY = ("1e-11", "1e-10")
SENSITIVITY_FACTOR = 10.0
U_34 = 0.07        # m/s, the inflow speed: the velocity scale of 3.4's relative field differences
SLOW_CASES += [Case(f"flow_upright_wall-{v}", "flow_upright_wall",
                    ("--variant", v, "--cells", "120", "--max-steps", "30", "--output-interval", "0.01"),
                    checkpoint_interval=None, stem=f"flow_upright_wall_{v}", scales={"u": U_34, "v": U_34},
                    particles=PARTICLES_S3_4[v], sensitivity=SENSITIVITY, sensitive_particles=("x",),
                    sensitive_results=("tip_displacement_max", "tilt_max_deg", "peak_strain", "drift_end"))
               for v in ("a", "b")]
CASES += [Case(f"flow_inclined_plate-{v}", "flow_inclined_plate", ("--variant", v, "--cells", "120", "--max-steps", "30"),
               checkpoint_interval=None, stem=f"flow_inclined_plate_{v}", particles=PARTICLES_S3_5[v],
               sensitivity=SENSITIVITY, sensitive_particles=("x",), sensitive_results=("peak_strain",))
          for v in ("a", "b")]


def params(restart=False):
    """The cases as pytest parameters (the slow ones marked); ``restart``: only those with a
    checkpoint interval."""
    import pytest
    keep = (lambda c: c.checkpoint_interval is not None) if restart else (lambda c: True)
    return [pytest.param(c, id=c.id) for c in CASES if keep(c)] + \
        [pytest.param(c, id=c.id, marks=pytest.mark.slow) for c in SLOW_CASES if keep(c)]
