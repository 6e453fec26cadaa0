"""A session cache of the brief case runs, shared by the rank and the restart tests: each
entry of :data:`tests.cases.registry.CASES` runs once per rank count (with its checkpoint
interval, so the run that the rank test compares also left the checkpoint the restart test
starts from; writing a checkpoint does not change the run)."""
import pytest

from tests.cases.helpers import run_case
from tests.cases.registry import TIGHT


class CaseRuns:
    def __init__(self, factory):
        self.factory, self.done = factory, {}

    def uninterrupted(self, case, nprocs):
        """Output directory and log of the whole brief run on ``nprocs`` ranks."""
        key = (case.id, nprocs)
        if key not in self.done:
            out = self.factory.mktemp(f"{case.id}-{nprocs}")
            ck = () if case.checkpoint_interval is None else ("--checkpoint-interval", case.checkpoint_interval)
            proc = run_case(nprocs, case.script, out, *case.args, *self.solver(case), *ck)
            self.done[key] = (out, proc.stderr)
        return self.done[key]

    def perturbed(self, case, rtol):
        """Output directory of the brief run on 1 rank with the pressure solved to ``rtol``
        instead of TIGHT's (a perturbation of the solve, for the scene's sensitivity)."""
        key = (case.id, "rtol", rtol)
        if key not in self.done:
            out = self.factory.mktemp(f"{case.id}-1-rtol{rtol}")
            run_case(1, case.script, out, *case.args, "-pressure_ksp_rtol", rtol, "-pressure_ksp_atol", "1e-30")
            self.done[key] = out
        return self.done[key]

    @staticmethod
    def solver(case):
        return TIGHT if case.uses_pressure else ()


@pytest.fixture(scope="session")
def case_runs(tmp_path_factory):
    return CaseRuns(tmp_path_factory)
