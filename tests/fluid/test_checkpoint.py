"""The fluid stage's checkpoint holds its complete state: a run checkpointed
after 13 steps and restarted in a freshly built solver ends its 24 steps bit for bit like
the uninterrupted run, for each interface and each kind of side that carries state of its
own: THINC (its sweep order alternates, so an odd step count shows it), the level set (its
gradients, its reinitialisation every 2nd step, its target volume and last shift), a fixed
obstacle (its closed faces), an open top and an open right side (the normal velocity on the
boundary face is an unknown there, a node beyond the owned cells), an inflow/outflow channel
(the inflow volume).  Every field of the stage's state, owned nodes and high-side boundary
faces, is compared bitwise, with the step count, t, the next Δt and the diagnostics.
Measured: all bitwise (before the fix of the boundary faces every scene differed, u by
1.5e-4 (channel) to 0.28 m/s (open right) after 12 steps; without THINC's or the level set's
step counter every scene differs).
"""
import numpy as np
import pytest

from cipedem.fluid import FluidSolver, LevelSet, Thinc, TimeStep
from cipedem.geometry import Rectangle
from cipedem.parallel import boundary as bc
from cipedem.parallel.grid import Grid
from cipedem.simulation import Output, Simulation

A = 0.146


def _scene(kind):
    sides = {"top": bc.Open()}
    if kind == "open-right":
        sides["right"] = bc.Open()
    if kind == "channel":
        sides = {"left": bc.Inflow(velocity=0.5, depth=0.2), "right": bc.Outflow(), "top": bc.Open()}
    g = Grid(n=(16, 16), extent=((0, 4 * A), (0, 4 * A)), sides=sides)
    fs = FluidSolver(g, interface=LevelSet(reinit_iters=2, reinit_every=2) if kind == "levelset" else Thinc(),
                     time_step=TimeStep(cfl=0.5))
    X, Y = g.cell_centres()
    psi = Rectangle(-np.inf, -np.inf, A, 2 * A).signed_distance(X, Y)
    if kind == "channel":
        fs.set_state(0.2 - Y, u=np.full(g.shape_local, 0.5))
    elif kind == "obstacle":
        fs.set_state(psi, phi_s=((X > 0.3) & (X < 0.36) & (Y < 0.06)).astype(float))
    else:
        fs.set_state(psi)
    return g, fs


def _state(g, fs):
    out = {}
    for name, f in fs.state().fields.items():
        g.halo(f)
        a = f.a.copy()
        out[name] = a[g.G:-g.G + 1 or None, g.G:-g.G + 1 or None]   # owned nodes and the high-side faces
    return out


@pytest.mark.parametrize("kind", ["thinc", "levelset", "obstacle", "open-right", "channel"])
def test_fluid_restart_is_bit_identical(kind, tmp_path):
    g, fs = _scene(kind)
    # the uninterrupted run writes the same checkpoint at step 13 (a checkpoint has the
    # pressure preconditioner rebuilt at the next assembly, as the restarted run must)
    whole = Simulation(g, fluid=fs, end_time=10.0, max_steps=13, output=Output(progress=False)).run()
    whole.write_checkpoint(str(tmp_path / "whole.h5"))
    whole.max_steps = 24
    whole.run()
    g2, fs2 = _scene(kind)
    Simulation(g2, fluid=fs2, end_time=10.0, max_steps=13, output=Output(progress=False)).run().write_checkpoint(
        str(tmp_path / "ck.h5"))
    g3, fs3 = _scene(kind)
    again = Simulation(g3, fluid=fs3, end_time=10.0, max_steps=24,
                       output=Output(progress=False)).restart(str(tmp_path / "ck.h5"))
    again.run()
    a, b = _state(g, fs), _state(g3, fs3)
    bad = [k for k in a if not np.array_equal(a[k].view(np.uint8), b[k].view(np.uint8))]
    print(f"{kind}: t {whole.t!r} / {again.t!r}; fields that differ: {bad}; "
          + ", ".join(f"{k} {np.abs(a[k] - b[k]).max():.1e}" for k in bad))
    assert again.step_count == whole.step_count == 24
    assert again.t == whole.t and fs3.dt_limit(again.clock) == fs.dt_limit(whole.clock)
    assert not bad
    assert fs3.last["drift"] == fs.last["drift"] and fs3.V_in == fs.V_in


def test_restart_with_no_steps_left_keeps_the_diagnostics(tmp_path):
    """A checkpoint written at the end and restarted with nothing left to run: the stage's
    last diagnostics (which a case reports, e.g. the drift) and the diagnostics line are the
    finished run's."""
    g, fs = _scene("thinc")
    whole = Simulation(g, fluid=fs, end_time=10.0, max_steps=6, output=Output(progress=False)).run()
    whole.write_checkpoint(str(tmp_path / "ck.h5"))
    g2, fs2 = _scene("thinc")
    again = Simulation(g2, fluid=fs2, end_time=10.0, max_steps=6,
                       output=Output(progress=False)).restart(str(tmp_path / "ck.h5"))
    again.run()
    print(whole.diagnostics_line())
    assert again.step_count == 6 and fs2.last == fs.last
    assert again.diagnostics_line() == whole.diagnostics_line()


def test_restart_with_a_lagged_preconditioner(tmp_path):
    """With ``pc_lag`` 4 (the AMG hierarchy rebuilt every 4th assembly) a restart rebuilds it
    on its first step, from the restored matrix, and keeps the lag's schedule; the hierarchy
    the uninterrupted run reuses there was built from an earlier matrix, so the two agree to
    the solver's tolerance, not bitwise (rtol 1e-12: measured 5.3e-12 relative difference in
    u, v, p, C at step 30, restarted at step 17).
    Before the fix the restarted solve reused the hierarchy of the start-up solve (the t = 0
    density, the incompressible limit) and CG diverged."""
    from cipedem.fluid import PressureSettings

    def scene():
        g = Grid(n=(24, 24), extent=((0, 4 * A), (0, 4 * A)), sides={"top": bc.Open()})
        fs = FluidSolver(g, time_step=TimeStep(cfl=0.5), pressure=PressureSettings(rtol=1e-12, atol=1e-30, pc_lag=4))
        X, Y = g.cell_centres()
        fs.set_state(Rectangle(-np.inf, -np.inf, A, 2 * A).signed_distance(X, Y))
        return g, fs

    g, fs = scene()
    whole = Simulation(g, fluid=fs, end_time=10.0, max_steps=30, output=Output(progress=False)).run()
    g2, fs2 = scene()
    Simulation(g2, fluid=fs2, end_time=10.0, max_steps=17, output=Output(progress=False)).run().write_checkpoint(
        str(tmp_path / "ck.h5"))
    g3, fs3 = scene()
    again = Simulation(g3, fluid=fs3, end_time=10.0, max_steps=30,
                       output=Output(progress=False)).restart(str(tmp_path / "ck.h5"))
    again.run()
    a, b = _state(g, fs), _state(g3, fs3)
    rel = max(np.abs(a[k] - b[k]).max() / np.abs(a[k]).max() for k in ("u", "v", "p", "liquid"))
    print(f"pc_lag 4: restart at step 17, relative difference at step 30 {rel:.2e}, "
          f"t {abs(again.t - whole.t) / whole.t:.1e}; assemblies {fs.pressure_solver.nassembly} / "
          f"{fs3.pressure_solver.nassembly}")
    assert fs3.pressure_solver.nassembly == fs.pressure_solver.nassembly
    assert rel < LAGGED, f"relative difference {rel:.2e}"


LAGGED = 5e-11   # measured 5.3e-12 (t: 2.7e-14)
