#!/usr/bin/env bash
# Wall-clock timing of whole `tcp` runs, back to back and after idle, of one or more builds.
#
#   tools/bench_tcp.sh [-n RUNS] [-i IDLE_S] [-a "TCP ARGS"] CLOUD BIN...
#
# Each build runs RUNS times back to back, interleaved with the others (so a change in the
# machine's speed hits all alike), then RUNS/5 times (at least 3) each after IDLE_S seconds of
# sleep, which is how a user runs `tcp` once. Prints the median and best per build and mode.
# Both modes matter: on a virtual machine that hands free memory back to its host, a run after
# idle can cost several times a run back to back (docs/TUNING.md, session 44).
#
# Example (the README's bench scan):
#   flangecal simulate --out /tmp/bench --spacing 0.125 --seed 2
#   tools/bench_tcp.sh -n 30 /tmp/bench/p01.ply target/release/flangecal /tmp/flangecal-before
set -euo pipefail
runs=30
idle=10
args="--flange 50 --json"
while getopts "n:i:a:h" opt; do
  case $opt in
    n) runs=$OPTARG ;;
    i) idle=$OPTARG ;;
    a) args=$OPTARG ;;
    h) sed -n '2,14p' "$0"; exit 0 ;;
    *) sed -n '2,14p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
if [ $# -lt 2 ]; then
  sed -n '2,14p' "$0"
  exit 2
fi
cloud=$1
shift
[ -f "$cloud" ] || { echo "error: no cloud at $cloud" >&2; exit 2; }
for b in "$@"; do
  [ -x "$b" ] || { echo "error: $b is not an executable build" >&2; exit 2; }
  # A run refused as bad input or usage (exit 2) would be timed as if it had measured.
  rc=0
  # shellcheck disable=SC2086
  "$b" tcp "$cloud" $args >/dev/null 2>&1 || rc=$?
  [ "$rc" -le 1 ] || { echo "error: $b tcp $cloud $args exits $rc (bad input or usage)" >&2; exit 2; }
done
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# One timed run of build $1 (mode $2) in microseconds, appended to $out.
time_run() {
  local s e
  s=$(date +%s%N)
  # shellcheck disable=SC2086
  "$1" tcp "$cloud" $args >/dev/null 2>&1 || true
  e=$(date +%s%N)
  echo "$2 $1 $(((e - s) / 1000))" >>"$out"
}
for _ in $(seq 1 "$runs"); do
  for b in "$@"; do time_run "$b" back-to-back; done
done
idle_runs=$((runs / 5 < 3 ? 3 : runs / 5))
for _ in $(seq 1 "$idle_runs"); do
  for b in "$@"; do
    sleep "$idle"
    time_run "$b" after-idle
  done
done
for mode in back-to-back after-idle; do
  for b in "$@"; do
    awk -v m="$mode" -v b="$b" '$1 == m && $2 == b { print $3 }' "$out" | sort -n |
      awk -v m="$mode" -v b="$b" '{ v[NR] = $1 } END {
        med = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
        printf "%-12s %-40s n %3d  median %7.1f ms  best %7.1f ms\n", m, b, NR, med / 1000, v[1] / 1000
      }'
  done
done
