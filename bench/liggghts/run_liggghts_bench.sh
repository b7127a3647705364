#!/usr/bin/env bash
# LIGGGHTS side of the ballastgrid throughput benchmark.
#
# Runs in.ballast_bench (next to this script) with one MPI process in a fresh
# temporary directory and prints, on stdout, one machine-readable line per timed
# phase:
#   liggghts phase=settle steps=N atoms=A seconds=T sphere_steps_per_s=X
#   liggghts phase=dense  steps=N atoms=A seconds=T sphere_steps_per_s=X
# plus '#' comment lines (timing breakdown of the dense phase, bed state).
# sphere_steps_per_s = atoms * steps / seconds, from LIGGGHTS' own
# "Loop time of T on P procs for N steps with A atoms" line.
#
# Usage: run_liggghts_bench.sh [--steps N] [--settle-steps M] [--quick]
#                              [--seed PRIME] [--keep DIR]
#   --steps N         timed steps per phase (default 20000)
#   --settle-steps M  untimed steps between the two timed phases (default
#                     max(0, 50000 - N) = 30000 for N = 20000, so that the dense
#                     phase starts 0.5 s (simulated) after the fill, when the bed
#                     has settled: body KE ~1e-4 of its peak)
#   --quick           smoke test: --steps 1000 --settle-steps 1000
#   --seed PRIME      insertion seed, must be a prime > 10000 (default 15485863)
#   --keep DIR        copy log.liggghts and bed.txt to DIR before cleaning up
# Environment: LIGGGHTS=/path/to/liggghts (default: liggghts on PATH).
# Exit status: 0 ok, 1 usage, 2 liggghts missing, 3 run failed / bad output.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
input="$here/in.ballast_bench"

steps=20000
settle_steps=""   # default: max(0, 50000 - steps), i.e. the dense phase starts 0.5 s after the fill
seed=15485863
keep=""
nclumps=1605
skin=0.004

die() { echo "run_liggghts_bench.sh: error: $1" >&2; exit "${2:-1}"; }
is_uint() { [[ "$1" =~ ^[0-9]+$ ]]; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --steps)        [[ $# -ge 2 ]] || die "--steps needs a value"; steps="$2"; shift 2 ;;
    --settle-steps) [[ $# -ge 2 ]] || die "--settle-steps needs a value"; settle_steps="$2"; shift 2 ;;
    --quick)        steps=1000; settle_steps=1000; shift ;;
    --skin)         [[ $# -ge 2 ]] || die "--skin needs a value [m]"; skin="$2"; shift 2 ;;
    --seed)         [[ $# -ge 2 ]] || die "--seed needs a value"; seed="$2"; shift 2 ;;
    --keep)         [[ $# -ge 2 ]] || die "--keep needs a directory"; keep="$2"; shift 2 ;;
    -h|--help)      sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *)              die "unknown option '$1' (try --help)" ;;
  esac
done

is_uint "$steps" && [[ "$steps" -gt 0 ]] || die "--steps must be a positive integer"
if [[ -z "$settle_steps" ]]; then
  settle_steps=$(( steps < 50000 ? 50000 - steps : 0 ))
fi
is_uint "$settle_steps" || die "--settle-steps must be a non-negative integer"
is_uint "$seed" && [[ "$seed" -gt 10000 ]] || die "--seed must be an integer > 10000"
# LIGGGHTS requires prime seeds > 10000; check here to give a clear message.
for ((d = 2; d * d <= seed; d++)); do
  (( seed % d )) || die "--seed $seed is not prime (LIGGGHTS requires a prime > 10000)"
done
[[ -f "$input" ]] || die "input file not found: $input" 3

lmp="${LIGGGHTS:-liggghts}"
if ! command -v "$lmp" >/dev/null 2>&1; then
  die "LIGGGHTS executable '$lmp' not found. Install it (Debian: apt-get install liggghts) or set LIGGGHTS=/path/to/liggghts." 2
fi

work="$(mktemp -d "${TMPDIR:-/tmp}/liggghts_bench.XXXXXX")"
cleanup() { rm -rf -- "$work"; }
trap cleanup EXIT
trap 'exit 130' INT TERM

log="$work/log.liggghts"
# One MPI process. The Debian binary runs as an MPI singleton without mpirun
# (checked on Debian 12 / OpenMPI 4.1), which avoids mpirun's --allow-run-as-root.
set +e
( cd "$work" && "$lmp" -in "$input" -echo none -nocite -log "$log" -screen "$work/screen.txt" \
    -var steps "$steps" -var settle_steps "$settle_steps" -var seed "$seed" \
    -var nclumps "$nclumps" -var skin "$skin" -var outdir "$work" )
rc=$?
set -e

if [[ -n "$keep" ]]; then
  mkdir -p -- "$keep"
  cp -f -- "$log" "$keep/" 2>/dev/null || true
  cp -f -- "$work/bed.txt" "$keep/" 2>/dev/null || true
fi

if [[ $rc -ne 0 ]] || grep -q '^ERROR' "$log" 2>/dev/null; then
  echo "run_liggghts_bench.sh: error: liggghts failed (exit $rc). Last lines of its output:" >&2
  tail -n 25 "$work/screen.txt" "$log" >&2 2>/dev/null || true
  exit 3
fi

# ---- parse the log -----------------------------------------------------------
awk -v want_clumps="$nclumps" -v steps="$steps" -v settle_steps="$settle_steps" -v seed="$seed" '
  NR == 1 && /^LIGGGHTS/ { version = $0 }
  function fail(msg) { print "run_liggghts_bench.sh: error: " msg > "/dev/stderr"; bad = 1; exit 3 }
  /^INFO: Particle insertion .*: inserted [0-9]+ particle templates/ {
    for (i = 1; i <= NF; i++) if ($i == "inserted") inserted += $(i + 1)
  }
  /^BENCH-PHASE / { phase = $2; next }
  /^Loop time of / && phase != "" {
    # Loop time of T on P procs for N steps with A atoms
    sec[phase] = $4; procs[phase] = $6; nsteps[phase] = $9; atoms[phase] = $12
    order[++nph] = phase; cur = phase; phase = ""; next
  }
  /^[A-Za-z]+ +time \(%\) = / && cur != "" {
    # Pair  time (%) = 0.128 (7.61)
    lab = $1; pct = $NF; gsub(/[()]/, "", pct)
    brk[cur] = brk[cur] sprintf(" %s=%.1f%%", lab, pct)
    if (lab == "Modify" || lab == "Modfy") hasmod[cur] = 1
    next
  }
  /^(Nlocal|Neighs|Total #)/ { cur = "" }
  /^BENCH-AFTER phase=settle / { after_settle = $0 }
  /^BENCH-AFTER phase=untimed / { after_untimed = $0 }
  /^BENCH-BED / { bed = $0 }
  /^WARNING/ && !/Energy calculated for multisphere/ { warn[++nw] = $0 }
  END {
    if (bad) exit 3
    if (inserted != want_clumps)
      fail(sprintf("LIGGGHTS inserted %d clumps, expected %d (insertion region too full?)", inserted, want_clumps))
    if (!("settle" in sec) || !("dense" in sec)) fail("could not find the timed Loop time lines in the log")
    for (k = 1; k <= nph; k++) {
      p = order[k]
      if (procs[p] != 1) fail("expected 1 MPI process, log says " procs[p])
      if (atoms[p] != 2 * want_clumps) fail(sprintf("phase %s ran with %d atoms, expected %d", p, atoms[p], 2 * want_clumps))
      printf "liggghts phase=%-6s steps=%d atoms=%d seconds=%.3f sphere_steps_per_s=%.3e\n", \
             p, nsteps[p], atoms[p], sec[p], atoms[p] * nsteps[p] / sec[p]
    }
    sub(/^LIGGGHTS \(Version /, "", version); sub(/\).*$/, "", version)
    printf "# liggghts config: version=\"%s\" procs=1 steps=%d settle_steps=%d seed=%d dt=1e-5\n", version, steps, settle_steps, seed
    note = hasmod["dense"] ? "" : " (LIGGGHTS 3.8 prints no Modify line: fixes incl. multisphere integration, walls, gravity are in Other)"
    printf "# liggghts dense breakdown:%s%s\n", brk["dense"], note
    printf "# liggghts settle breakdown:%s\n", brk["settle"]
    printf "# liggghts inserted clumps=%d atoms=%d\n", inserted, 2 * inserted
    if (after_settle != "")  { sub(/^BENCH-AFTER /, "", after_settle);  print "# liggghts after settle phase: " after_settle }
    if (after_untimed != "") {
      sub(/^BENCH-AFTER /, "", after_untimed); print "# liggghts before dense phase: " after_untimed
      for (i = 1; i <= split(after_untimed, kv, " "); i++) if (kv[i] ~ /^ke=/) { ke0 = substr(kv[i], 4) + 0 }
      # settled bed (default run): ~0.015 J; peak during the fall ~120 J
      if (ke0 > 0.1) printf "# liggghts NOTE: bed not settled before the dense phase (body KE %.3g J > 0.1 J); use more --settle-steps\n", ke0
    }
    if (bed != "") { sub(/^BENCH-BED /, "", bed); print "# liggghts bed after dense phase: " bed " (z in m, ke = body kinetic energy from compute ke/multisphere, J)" }
    for (k = 1; k <= nw; k++) print "# liggghts " warn[k]
  }
' "$log"
