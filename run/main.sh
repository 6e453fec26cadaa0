#!/usr/bin/env bash
# The main scene on 2 ranks, with all set-up done first (README: "Run the main scene").
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exec bash "$here/run/case" dam_break -n 2 "$@"
