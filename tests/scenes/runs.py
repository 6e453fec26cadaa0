"""One run of a scene per (variant, rank count) and session, shared by the tests that assert
on it; each run prints its wall time (the scene tests' cost, for the suite's budget)."""
import time

from tests.cases.helpers import results, run_case, sensors

#: the rank counts every scene test asserts its behaviours on (the test's parameter)
RANKS = (1, 2)
RANK_IDS = ("1rank", "2ranks")

_RUNS = {}


def scene_run(factory, script, variant, nprocs, *args, stem=None, read_sensors=False):
    """``cases/SCRIPT.py --variant VARIANT ARGS`` on ``nprocs`` ranks, once per session:
    its results JSON (and its sensors if ``read_sensors``)."""
    key = (script, variant, nprocs, args)
    if key not in _RUNS:
        out = factory.mktemp(f"{script}_{variant or 'x'}_{nprocs}r")
        var = ("--variant", variant) if variant else ()
        t0 = time.perf_counter()
        run_case(nprocs, script, out, *var, *args)
        wall = time.perf_counter() - t0
        name = stem or (f"{script}_{variant}" if variant else script)
        print(f"\n{name} on {nprocs} rank(s) {' '.join(map(str, args))}: {wall:.0f} s wall")
        _RUNS[key] = (results(out, name), sensors(out, name) if read_sensors else None)
    return _RUNS[key]
