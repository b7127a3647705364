#!/usr/bin/env bash
# Throughput of bench_dem (1 and 2 threads) against LIGGGHTS 3.8 (1 process) on the
# same ballast bed, in one invocation; prints a table with the ratios.
#   bash bench/run_benchmark.sh [--quick]        (after scripts/setup.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
args=()
[ "${1:-}" = "--quick" ] && args=(--quick)
bin=build/bench/bench_dem
[ -x "$bin" ] || { echo "error: $bin missing: run scripts/setup.sh first" >&2; exit 2; }
out=$(mktemp); trap 'rm -f "$out"' EXIT
"$bin" --threads 1 "${args[@]}" | tee -a "$out"
"$bin" --threads 2 "${args[@]}" | tee -a "$out"
bash bench/liggghts/run_liggghts_bench.sh "${args[@]}" | tee -a "$out"
rate() { grep "^$1 phase=$2 " "$out" | grep -- "$3" | sed 's/.*sphere_steps_per_s=//'; }
echo
printf '%-8s %16s %16s %16s %12s %12s\n' phase "ours 1 thread" "ours 2 threads" "LIGGGHTS 1 proc" "1T/LIGGGHTS" "2T/1T"
for ph in settle dense; do
  o1=$(rate ballastgrid $ph "threads=1"); o2=$(rate ballastgrid $ph "threads=2"); lg=$(rate liggghts $ph "")
  printf '%-8s %16s %16s %16s %12.2f %12.2f\n' $ph "$o1" "$o2" "$lg" \
    "$(awk "BEGIN{print $o1 / $lg}")" "$(awk "BEGIN{print $o2 / $o1}")"
done
echo "(sphere-steps per second; higher is better)"
