"""The slow validation runs inside CI's time (the standards: "mark the slow validation runs so
they can be selected, and run them in CI if time allows").

Every test runs as written, except that a test marked ``slow`` is skipped, with the reason in
the summary, once the session has run for ``CIPEDEM_SLOW_BUDGET_MIN`` minutes (default 65;
0: no budget).  The suite takes about 45 minutes on this 2-core machine on an ordinary day,
so nothing is skipped then; on a day the machine runs twice as slowly the last slow runs give
way and the suite still ends inside CI's 90 minutes.  The tests that are not marked slow
always run.
"""
import os
import time

import pytest

_START = time.monotonic()


def _budget_s():
    try:
        return 60.0 * float(os.environ.get("CIPEDEM_SLOW_BUDGET_MIN", "65"))
    except ValueError:
        raise pytest.UsageError("CIPEDEM_SLOW_BUDGET_MIN must be a number of minutes (0: no budget)")


def pytest_runtest_setup(item):
    budget = _budget_s()
    if budget > 0 and item.get_closest_marker("slow") is not None:
        used = time.monotonic() - _START
        if used > budget:
            pytest.skip(f"slow validation run skipped: the session has used {used / 60:.0f} of its "
                        f"{budget / 60:.0f} minutes for slow runs (CIPEDEM_SLOW_BUDGET_MIN)")
