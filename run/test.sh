#!/usr/bin/env bash
# Set up (if needed) and run the test suite (README: "Run the tests").
#   run/test.sh               default suite (about 10 minutes on 2 cores)
#   run/test.sh -m slow       the slow validation runs only
#   run/test.sh -m ""         everything
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/run/setup.sh"
source "$here/run/env.sh"
cd "$here"
args=("$@")
has_m=0
for a in "${args[@]}"; do [ "$a" = "-m" ] && has_m=1; done
[ $has_m -eq 1 ] || args=(-m "not slow" "${args[@]}")
exec python -m pytest -q -ra "${args[@]}"
