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
#: (measured up to 1.1e-11, test_ranks.py)
ROUNDOFF_40 = 40 * RTOL_TIGHT
STILL = {"u": 1.0, "v": 1.0}

#: The closed tank's pressure level (hydrostatic_tank, 12 x 24 cells, N = 288).  A closed box's
#: matrix pins its level only by the compressibility: a shift δ of p leaves the residual D δ
#: (D the diagonal dx dy / (K Δt²), the Laplacian's rows summing to 0), so a solve stopped at
#: |r| <= rtol |b| could leave the level off by Σr / ΣD <= rtol √N |b| / ΣD, 4.4e-6 of max p
#: (5.68e3 Pa) in the initial solve (compressibility scaled by 1e-8, ΣD = 1.36e-9) and the rank
#: counts' preconditioners stop at different iterates (measured 2.6e-11 of max p, 7.6e-10
#: earlier).  The pressure solver now pins the initial solve's level exactly
#: (cipedem.fluid.pressure.PressureSolver._level: Σ D p = 0), and each later solve (ΣD 1e7 times
#: larger) moves it by at most 4.2e-13 of max p, 1.7e-11 over the 40 steps: the level is held to
#: the brief runs' round-off bound as the shape (measured 1.2e-13 and 9.2e-14 on 2026-12-25).
TANK_LEVEL_RTOL = ROUNDOFF_40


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
    ``level_rtol``: fields compared as a uniform level plus a shape: the mean of the difference
    (the level) bounded by this (relative to the field's max), the difference less its mean by
    ``ranks_rtol`` (a closed box's p, whose level only the compressibility pins:
    :data:`TANK_LEVEL_RTOL`).
    ``scales``: a floor for the denominator of the relative difference of a field whose
    values are round-off (the still tank's velocities: 1 m/s, where √(g h) is 2.4 m/s).
    ``uses_pressure``: whether the run solves the pressure (then :data:`TIGHT` is passed).
    ``particles``: how many particles the last record holds (so a bitwise comparison of
    them is not one of two empty sets).  ``particles_rtol``: bound on the relative max
    difference of the particles' real-valued fields between rank counts (0: bitwise; a
    coupled case's particles feel the fluid, whose pressure solve differs by round-off).
    ``particles_rtol_fields`` / ``particles_atol``: relative / absolute (SI units) bounds of
    named particle fields instead (the others then unchecked).  ``spin_from_velocity``: the
    spins' bound follows from the velocities' (``particles_rtol``): a contact's tangential
    impulse changes a disk's r ω by twice what it changes its v (I = m r²/2), so
    δω <= 2 δv / r_min, relative to max |ω|: 2 ``particles_rtol`` max|v| / (r_min max|ω|), the
    ratio from the 1-rank record.  ``displacement_rtol``: the particles' positions compared as
    displacements from the first record: max |δx| within this times the largest displacement
    on 1 rank (not relative to max |x|, of which the motion is a small part).  ``time_rtol``: bound on the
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
    level_rtol: Dict[str, float] = field(default_factory=dict)
    restart_rtol: float = 0.0
    stem: str = ""
    uses_pressure: bool = True
    scales: Dict[str, float] = field(default_factory=dict)
    particles: int = 0
    particles_rtol: float = 0.0
    particles_rtol_fields: Dict[str, float] = field(default_factory=dict)
    particles_atol: Dict[str, float] = field(default_factory=dict)
    spin_from_velocity: bool = False
    displacement_rtol: float = 0.0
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
        return not (self.particles_rtol or self.particles_rtol_fields or self.particles_atol or self.sensitivity
                    or self.displacement_rtol)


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
         checkpoint_interval=0.1, ranks_rtol=ROUNDOFF_40, level_rtol={"p": TANK_LEVEL_RTOL}, restart_rtol=5e-11,
         scales=STILL),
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
    # the same with the direct forcing (the default is the free slip, whose face coefficients are
    # halo'd and whose slip enters the source): the other law's state through ranks and restarts
    Case("concave_body-a-direct", "concave_body", ("--variant", "a", "--cells", "40", "--max-steps", "40",
                                                   "--output-interval", "0.02", "--exchange", "direct"),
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
    # the grains fall into the hollow and hit the body near step 30; their spins, from those
    # contacts, are small against their speed (max|v| / (r_min max|ω|) = 2.3 at step 40): the
    # spins' bound 2 x 2.3 x ROUNDOFF_40 = 1.9e-10 (measured 4.2e-12 on 2026-12-24, 2.1e-11 before)
    Case("body_and_particles", "body_and_particles", ("--cells", "40", "--max-steps", "40", "--output-interval", "0.02"),
         checkpoint_interval=0.05, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11, particles=174, particles_rtol=ROUNDOFF_40,
         spin_from_velocity=True),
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
#: positions as displacements from the start (the wall's, by step 100: 1.6 mm bowing (a),
#: 11 mm sliding (b)), which the velocities carry: the same 1e-10 relative to the largest
#: displacement.  The positions' own round-off (half an ulp of |x| = 0.03-0.04 m a sub-step,
#: about 1000 sub-steps) is 2e-12 (a) / 4e-13 (b) of that displacement, under the bound.
#: Measured (2026-12-24): 3.0e-14 (a), 1.8e-14 (b): the displacements agree far closer than
#: the tolerance allows (as the velocities do)
SLOW_CASES += [Case(f"dam_break_elastic_wall-{v}", "dam_break_elastic_wall",
                    ("--variant", v, "--cells", "48", "--max-steps", "100", "--output-interval", "0.01"),
                    checkpoint_interval=None, stem=f"dam_break_elastic_wall_{v}", ranks_rtol=100 * RTOL_TIGHT,
                    particles=PARTICLES_S3_3[v], particles_rtol_fields={"v": 100 * RTOL_TIGHT},
                    displacement_rtol=100 * RTOL_TIGHT)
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
#: perturbation of that size; the test runs the entry on 1 rank also at rtol 1e-11, 1e-10, 1e-9
#: and 1e-8 (perturbations 10 to 10⁴ times as large, which cross thresholds the same way) and bounds
#: every difference of the rank counts by SENSITIVITY_FACTOR times the largest of those runs'
#: differences from the rtol 1e-12 run: the factor allows for other cells crossing on the
#: other rank count.  The 1e-9 run was added with the free slip as the default (2026-12-24): on
#: 3.5a the rank counts then part by 4.8e-8 (v) after an interface cell steps at step 3 (the
#: difference 1.9e-10 there, 2e-13 at step 2), and the solves perturbed to 1e-11 and 1e-10
#: cross no threshold (3.5e-10), the one to 1e-9 the same one (v 4.9e-8, phi_s 7.5e-9 as the
#: rank counts' 7.5e-9): a probe of two sizes can miss the threshold the rank count crosses.
#: Measured on this machine with the free slip (rank counts / the largest perturbed response;
#: 2026-12-24): 3.4a fields 1.7e-7 / 1.8e-7, particles 1.1e-11 / 7.0e-12 m, tilt 3.5e-8 / 2.1e-8
#: deg; 3.4b fields 7.2e-8 / 1.4e-6, particles 3.2e-12 / 2.9e-11 m; 3.5a fields 4.8e-8 / 4.9e-8,
#: particles 6.6e-12 / 6.6e-12 m, peak strain 1.4e-9 / 1.4e-9; 3.5b fields 2.4e-5 / 1.2e-5,
#: particles 1.1e-9 / 5.5e-9 m: the bounds sit 3 to 7300 times above the measured (the test
#: prints each).  With the direct forcing (the probe of two sizes): 3.4a fields 3.2e-6 / 2.5e-5,
#: 3.4b 2.8e-4 / 2.9e-4, 3.5a 6.5e-7 / 6.0e-7, 3.5b 4.0e-7 / 4.0e-7.  A fixed bound failed on
#: another machine when the threshold step fell elsewhere (3.4's tilt 3.3e-6 deg against 1.2e-6).
#: The 1e-8 run (the pressure's default tolerance) was added when 3.5b failed from a fresh clone on
#: a restarted machine (2026-12-24, 23:00 UTC): its rank counts parted by t 3.15e-7 and peak
#: strain 8.84e-7 against bounds of 5.7e-8 and 1.9e-7 from the three smaller probes, which
#: crossed none of the thresholds the rank counts crossed; the solve perturbed to 1e-8 crosses
#: the same (t 3.20e-7, peak strain 8.93e-7, p 7.60e-8 against the rank counts' 7.39e-8): the
#: bounds now sit 10 to 34 times above 3.5b's measured differences.
SENSITIVITY = ("1e-11", "1e-10", "1e-9", "1e-8")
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

# waves (issue #27): a brief flume (the wave at once, no ramp: it is made in the first step) with
# each wave maker, and a solitary wave placed at t = 0 and one made by the piston
CASES += [Case(f"wave_flume-{m}", "wave_flume", ("--maker", m, "--cells", "20", "--cells-per-height", "4", "--ramp", "0",
                                                "--max-steps", "40", "--output-interval", "0.1"),
               checkpoint_interval=0.1, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11)
          for m in ("inflow", "piston")]
CASES += [Case(f"solitary_wave-{m}", "solitary_wave", ("--maker", m, "--cells", "5", "--max-steps", "40",
                                                      "--output-interval", "0.05"),
               checkpoint_interval=0.05, ranks_rtol=ROUNDOFF_40, restart_rtol=5e-11)
          for m in ("initial", "piston")]

#: the scene beyond the paper, a solitary wave against a blockwork breakwater (issue #27), at its
#: coarsest grid (200 cells, d = 5 mm, 544 disks) for 40 steps (0.31 s: the wave's front at the
#: breakwater).  Its rank counts part by a threshold of the liquid bookkeeping around the solid,
#: as 3.4's and 3.5's (the liquid 2.8e-10 apart where the velocities are 1.1e-11, 2026-12-25):
#: the bounds are the scene's measured sensitivity (SENSITIVITY, above).  A restart on the other
#: rank count stays within the restart bound (the particles by the same round-off bound as the
#: fields)
CASES += [Case("wave_breakwater", "wave_breakwater", ("--cells", "200", "--max-steps", "40", "--output-interval", "0.05"),
               checkpoint_interval=0.05, restart_rtol=5e-11, particles=544, particles_rtol=100 * RTOL_TIGHT,
               sensitivity=SENSITIVITY, sensitive_particles=("x",),
               sensitive_results=("force_peak", "peak_strain", "drift_end"))]

def params(restart=False):
    """The cases as pytest parameters (the slow ones marked); ``restart``: only those with a
    checkpoint interval."""
    import pytest
    keep = (lambda c: c.checkpoint_interval is not None) if restart else (lambda c: True)
    return [pytest.param(c, id=c.id) for c in CASES if keep(c)] + \
        [pytest.param(c, id=c.id, marks=pytest.mark.slow) for c in SLOW_CASES if keep(c)]
