#!/usr/bin/env bash
# Set up (if needed) and run the whole test suite (README: "Run the tests").
#   run/test.sh                   everything, the slow validation runs and the scenes included (40 min on 2 cores: 2406 s of pytest, fresh clone, 2026-12-25;
#                                 slow runs that would start after 65 min are skipped: CIPEDEM_SLOW_BUDGET_MIN)
#   run/test.sh -m "not slow"     skip the slow validation runs and the scenes (9 min)
#   run/test.sh -m slow           only the slow validation runs
#   run/test.sh tests/parallel    one folder (any pytest arguments pass through)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/run/setup.sh"
source "$here/run/env.sh"
cd "$here"
# --durations: the 30 longest tests close the log (where the suite's time goes)
exec python -m pytest -q -ra --durations=30 "$@"
