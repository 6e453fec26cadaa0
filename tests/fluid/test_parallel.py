"""Rank agreement (DESIGN.md §5): the dam break after 50 steps on 1 and 2 ranks.

With a tight Krylov tolerance (rtol 1e-12) the gathered u, v, p and the liquid phase
function agree to 1e-8 relative (max-norm difference over max-norm of the field), for the
THINC interface and for the level set (whose volume correction uses global sums).
"""
import numpy as np
import pytest
from cipedem.testing import run_mpi


@pytest.mark.parametrize("interface,proc_sizes", [("thinc", (1, 2)), ("levelset", (1, 2)), ("thinc", (2, 1))])
def test_dam_break_one_vs_two_ranks(interface, proc_sizes):
    """Both cuts: across y (ranks stacked) and across x (the open top's kept face row then
    crosses the rank boundary)."""
    kw = dict(n=40, steps=50, ksp_rtol=1e-12, interface=interface)
    r1 = run_mpi(1, "cases.dam_break:rank_fields", **kw)
    r2 = run_mpi(2, "cases.dam_break:rank_fields", proc_sizes=proc_sizes, **kw)
    assert abs(float(r1["t"]) - float(r2["t"])) < 1e-12 * float(r1["t"])
    for k in ("u", "v", "p", "phi_l"):
        rel = np.abs(r1[k] - r2[k]).max() / np.abs(r1[k]).max()
        print(f"{k}: max relative difference 1 vs 2 ranks {rel:.2e}")
        assert rel < 1e-8


def test_driver_runs_the_fluid_stage_like_its_own_loop(tmp_path):
    """Through cipedem.simulation (Δt from dt_limit, output records) the dam break takes the
    same steps as FluidSolver.step and ends with identical fields."""
    import h5py

    from cases import dam_break
    from cipedem.simulation import Simulation
    g1, own = dam_break.build(n=24)
    for _ in range(15):
        own.step()
    g2, fs = dam_break.build(n=24)
    sim = Simulation(g2, [fs], end_time=1.0, max_steps=15, progress=False,
                     output=str(tmp_path / "db.h5"), output_interval=10.0)
    sim.run()
    assert fs.nstep == own.nstep == 15 and fs.t == own.t
    for a, b in ((own.u.f, fs.u.f), (own.v.f, fs.v.f), (own.p, fs.p)):
        assert np.array_equal(g1.gather(a), g2.gather(b))
    with h5py.File(tmp_path / "db.h5", "r") as f:
        rec = f["steps"][sorted(f["steps"])[-1]]
        assert rec.attrs["step"] == 15 and rec["fields/liquid"].shape == (24, 24)
