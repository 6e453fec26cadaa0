#!/usr/bin/env bash
# The main scene, with all set-up done first (README: "Run the main scene"): the paper's §3.3a,
# a dam break against an elastic wall supported at its base.
#
# Ranks: RANKS=N if given (RANKS=2 bash run/main.sh); otherwise 2 when the machine has at least
# 2 idle cores (nproc minus the 1-minute load average), else 1.  Why: every EDEM sub-step
# synchronises the ranks (7 sub-steps a fluid step here), so a rank that waits for a busy core
# stalls the other; on this project's quiet 2-core machine 2 ranks took 15.5-16.3 s and 1 rank
# 19.1-19.3 s (back to back, 2026-12-24), with one other simulation running 1 rank was 2.5x
# faster.  The results agree on 1 and 2 ranks to the printed digits (docs/running.md, "The
# main scene's rank count").
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -n "${RANKS:-}" ]; then
  case "$RANKS" in *[!0-9]*) ranks=0;; *) ranks=$((10#$RANKS));; esac
  if [ "$ranks" -lt 1 ]; then
    echo "run/main.sh: RANKS=$RANKS: the number of ranks must be a whole number >= 1" >&2; exit 2
  fi
  why="RANKS=$RANKS"
else
  cores="$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)"   # nproc counts OMP_NUM_THREADS (run/env.sh sets 1)
  load="$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo 0)"
  ranks="$(awk -v c="$cores" -v l="$load" 'BEGIN { print (c - l >= 2) ? 2 : 1 }')"
  why="$cores cores, load average $load; RANKS=2 to choose"
fi
echo "[main] the main scene (§3.3a) on $ranks rank(s) ($why)"
# Run again, it keeps the previous run's files: they move into out/dam_break_elastic_wall_a/
# previous-STAMP/ (a run never replaces another's silently).
exec bash "$here/run/case" dam_break_elastic_wall -n "$ranks" --variant a --overwrite move "$@"
