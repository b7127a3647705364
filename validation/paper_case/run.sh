#!/bin/bash
# The paper's own case (issue 6, section 4) on the reduced box: the paper's model (round,
# single-sized two-ball clumps) diagnosed against a recording made by the simulator's own
# high-fidelity run (angular, graded clumps: angular_graded.prm), the stand-in for the
# laboratory whose ballast the paper's authors believe interlocks more.
#   validation/paper_case/run.sh [OUT]      (BUILD=... for another build folder)
#   MODEL=apps/coupled_pullout/coupled_pullout.prm validation/paper_case/run.sh OUT
#                                           (the paper's box instead of the reduced one)
# Further settings from the environment (defaults in brackets): PULL, the pull distance [m]
# (0.02); RATE, the pull rate [m/s] (the model file's); HIFI_CURVE, the high-fidelity run's
# pullout.csv if it has been run already (recorded as it is: no angular sample prepared; at
# paper size docs/pullout/SSLA30_fem_0.5kN_angular_graded_10mm_s_60mm_pullout.csv, the
# angular run of the model file at RATE=0.01 with this folder's slot); the diagnosis's run counts GRID
# (starting grid, 5), SCAN (profile scan, 0), REPLICATES (6), FULL_FITS (2); JOBS (runs side
# by side, 2) and THREADS (solver threads per run, 1); SHAPE (the ballast-shape candidate,
# true) and SHAPE_SAMPLES (its samples per value, 1); LAB_SEED (the preparation seed of the recording's angular sample, 2013: not the
# model's, so that the candidate's samples are other packings than the recording's).
# Steps: prepare the samples (a 0.5 mm pull each: the two-ball model's, a second two-ball
# one from another seed, the high-fidelity one), take the model scatter from the two
# two-ball samples' baseline curves (RMS difference: the force's over its range, the
# porosity's as a porosity), record the high-fidelity pull-out with 1 % load-cell noise
# (make_recording, effect none), diagnose it with the two-ball model on its own sample
# (diagnose). Results: OUT/diagnosis/report.md, diagnosis.png; OUT/scatter.txt.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
bin=${BUILD:-$src/build}
out=$(mkdir -p "${1:-paper_case}" && cd "${1:-paper_case}" && pwd)
product="subsection Grid\n  set product file = $src/meshes/SSLA30.prm\nend\n"
model=${MODEL:-$src/tests/data/tiny_pullout.prm}
pull=${PULL:-0.02}
rate=""
[ -n "${RATE:-}" ] && rate="  set pull rate       = $RATE\n"
{ cat "$model" "$src/validation/paper_case/common.prm"; printf "$product"
  printf "subsection Pull-out\n  set pull distance   = $pull\n${rate}end\n"; } > "$out/two_ball.prm"
cat "$out/two_ball.prm" "$src/validation/paper_case/angular_graded.prm" > "$out/angular_graded.prm"
prepare() {  # model file, sample folder
  [ -f "$2/sample.h5" ] && return 0
  { cat "$1"; printf "subsection Output\n  set directory = $2\nend\nsubsection Pull-out\n  set pull distance = 0.0005\nend\n"; } > "$2.prm"
  echo "preparing $2 ..."
  "$bin/apps/coupled_pullout" "$2.prm" > "$2.log" 2>&1 || { tail -3 "$2.log"; exit 1; }
}
prepare "$out/two_ball.prm" "$out/sample_two_ball"
{ cat "$out/two_ball.prm"; printf "subsection Preparation\n  set seed = 4242\nend\n"; } > "$out/two_ball_other.prm"
prepare "$out/two_ball_other.prm" "$out/sample_two_ball_other"
# the scatter between the two two-ball samples over the whole pull
for s in two_ball two_ball_other; do
  if [ ! -f "$out/baseline_$s/pullout.csv" ]; then
    { cat "$out/two_ball.prm"; printf "subsection Sample\n  set sample file = $out/sample_$s/sample.h5\nend\nsubsection Output\n  set directory = $out/baseline_$s\nend\n"; } > "$out/baseline_$s.prm"
    echo "baseline on sample_$s ..."
    "$bin/apps/coupled_pullout" "$out/baseline_$s.prm" > "$out/baseline_$s.log" 2>&1
  fi
done
python3 - "$out" <<'PY' > "$out/scatter.txt"
import csv, math, sys, bisect
out = sys.argv[1]
def load(s):
    r = list(csv.DictReader(open(f"{out}/baseline_{s}/pullout.csv")))
    return [float(a["displacement_mm"]) for a in r], {c: [float(a[c]) for a in r] for c in ("force_kN", "porosity")}
xa, A = load("two_ball"); xb, B = load("two_ball_other")
def at(x, y, q):
    j = min(max(bisect.bisect_left(x, q), 1), len(x) - 1)
    return y[j - 1] + (q - x[j - 1]) / (x[j] - x[j - 1]) * (y[j] - y[j - 1])
for c in ("force_kN", "porosity"):  # the force's over its range, the porosity's as a porosity
    d = [A[c][i] - at(xb, B[c], q) for i, q in enumerate(xa)]
    rms = math.sqrt(sum(v * v for v in d) / len(d))
    print(c, rms / (max(A[c]) - min(A[c])) if c == "force_kN" else rms)
PY
force_scatter=$(awk '$1 == "force_kN" {printf "%.3f", $2}' "$out/scatter.txt")
porosity_scatter=$(awk '$1 == "porosity" {printf "%.4f", $2}' "$out/scatter.txt")
echo "model scatter between two two-ball samples: force $force_scatter of its range, porosity $porosity_scatter"
if [ -n "${HIFI_CURVE:-}" ]; then
# the laboratory's stand-in already run (its pullout.csv): recorded as it is
hifi="set pull-out curve          = $(cd "$(dirname "$HIFI_CURVE")" && pwd)/$(basename "$HIFI_CURVE")"
else
# the laboratory's stand-in: its own sample (another seed than the model's, whose
# preparation the ballast-shape candidate repeats with the candidate's ballast)
{ cat "$out/angular_graded.prm"; printf "subsection Preparation\n  set seed = ${LAB_SEED:-2013}\nend\n"; } > "$out/angular_graded_lab.prm"
prepare "$out/angular_graded_lab.prm" "$out/sample_angular"
hifi="set pull-out parameter file = $out/angular_graded_lab.prm
set sample file             = $out/sample_angular/sample.h5"
fi
cat > "$out/make_recording.prm" <<PRM
set test                    = pullout
$hifi
set pull distance           = $pull
set effect                  = none
set seed                    = 2013
set noise                   = 0.01
set recording               = $out/recording.csv
set truth                   = $out/truth.json
PRM
[ -f "$out/recording.csv" ] || "$bin/apps/make_recording" "$out/make_recording.prm"
cat > "$out/diagnose.prm" <<PRM
subsection Diagnosis
  set test                 = pullout
  set model parameter file = $out/two_ball.prm
  set recording            = $out/recording.csv
  set output directory     = $out/diagnosis
  set jobs                 = ${JOBS:-2}
end
subsection Criteria
  set starting grid        = ${GRID:-5}
  set profile scan         = ${SCAN:-0}
  set replicates           = ${REPLICATES:-6}
  set full fits            = ${FULL_FITS:-2}
end
subsection Pull-out
  set sample file                 = $out/sample_two_ball/sample.h5
  set threads per run             = ${THREADS:-1}
  set run folder                  = $out/runs
  set refit ballast-grid friction = true
  set ballast shape candidate     = ${SHAPE:-true}
  set shape samples               = ${SHAPE_SAMPLES:-1}
  set model scatter               = $force_scatter
  set porosity scatter            = $porosity_scatter
end
PRM
"$bin/apps/diagnose" "$out/diagnose.prm"
