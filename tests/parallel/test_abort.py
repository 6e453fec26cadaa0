"""No hang when one rank fails: an exception on any rank ends every rank
within seconds, the message printed once, through :mod:`cipedem.parallel.abort`.

Measured (2 ranks, this machine): a rank raising mid-run while the other waits in the
halo exchange of the next step: every rank has ended 0.27 s (rank 0 failing) and 1.33 s
(rank 1 failing: it waits a second in case rank 0 failed too) after the failure, exit status 1; an unwritable ``--output`` is refused before
any work, once, naming ``--output``, exit status 2.
"""
import os
import subprocess
import sys
import textwrap
import time

import pytest

from cipedem.testing import ROOT, _child_env, mpiexec_command

SCRIPT = textwrap.dedent("""
    import sys
    import time
    import cipedem  # noqa: F401
    from mpi4py import MPI
    from cipedem.parallel.grid import Grid
    from cipedem.fluid import FluidSolver
    from cipedem.geometry import Below
    from cipedem.simulation import Output, Simulation

    grid = Grid(n=(16, 16), extent=((0, 1), (0, 1)))
    fluid = FluidSolver(grid)
    X, Y = grid.cell_centres()
    fluid.set_state(Below(0.5).signed_distance(X, Y))
    sim = Simulation(grid, fluid=fluid, end_time=10.0, output=Output(progress=False))
    failing = int(sys.argv[1])

    def fail(sim, dt):
        if sim.step_count == 3 and MPI.COMM_WORLD.rank == failing:
            print(f"failing at {time.time()!r}", flush=True)
            raise RuntimeError(f"injected failure on rank {failing}")

    sim.hooks.add("before_step", fail)
    sim.run()
""")


def _run(args, timeout=60):
    t0 = time.perf_counter()
    proc = subprocess.run(mpiexec_command(2) + args, cwd=ROOT, env=_child_env(), capture_output=True, text=True,
                          timeout=timeout)
    return proc, time.perf_counter() - t0


@pytest.mark.mpi
@pytest.mark.parametrize("failing", [0, 1])
def test_one_rank_raising_ends_every_rank(failing, tmp_path):
    script = tmp_path / "fails.py"
    script.write_text(SCRIPT)
    proc, wall = _run([sys.executable, str(script), str(failing)])
    ended = time.time()
    text = proc.stdout + proc.stderr
    failed_at = float(text.split("failing at ")[1].split()[0])
    print(f"rank {failing} raising: exit {proc.returncode}, every rank ended {ended - failed_at:.2f} s after "
          f"the failure ({wall:.1f} s in all)")
    assert proc.returncode != 0
    assert ended - failed_at < 10.0
    assert text.count(f"RuntimeError: injected failure on rank {failing}") == 1, text[-3000:]


@pytest.mark.mpi
@pytest.mark.parametrize("output", ["/proc/cipedem", "/dev/null", "README.md/sub"])
def test_unwritable_output_refused_once(output):
    proc, wall = _run([sys.executable, os.path.join(ROOT, "cases", "dam_break.py"), "--cells", "20",
                       "--output", output])
    errors = [line for line in proc.stderr.splitlines() if "error:" in line]
    print(f"--output {output}: exit {proc.returncode} after {wall:.1f} s: {errors}")
    assert proc.returncode == 2
    assert len(errors) == 1 and f"--output {output}" in errors[0], proc.stderr[-2000:]
    assert wall < 30.0     # start-up included (7 s on a loaded 2-core machine)
