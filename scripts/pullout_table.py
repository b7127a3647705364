#!/usr/bin/env python3
"""Figures of pull-out runs as the README's pull-out tables give them.

usage: python3 scripts/pullout_table.py LABEL=RUN_DIR [LABEL=RUN_DIR ...]

For each coupled_pullout output directory (pullout.csv, summary.json): the inertial
number, the mean pull-out force over 0-2, 2-10, 10-20, 2-20, 20-40, 40-60 and 20-60 mm
(the mean of the recorded rows in [a, b), equally spaced in displacement; "-" for a
range with fewer than two rows),
the peak and its displacement, the elements ruptured by 20 mm and at the end and where
the first broke, the mean kinetic energy, the porosity in the measurement sphere (at the
start, its least and where, at the end), the wall clock. compare_runs gives the RMS
differences between runs; this gives the per-run figures.
"""
import csv
import json
import sys

RANGES = [(0, 2), (2, 10), (10, 20), (2, 20), (20, 40), (40, 60.1), (20, 60.1)]


def load(path):
    rows = list(csv.DictReader(open(path)))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main(args):
    if not args:
        sys.exit(__doc__)
    print("label | I | mean force [kN] " + " ".join("%g-%g" % (a, min(b, 60)) for a, b in RANGES)
          + " | peak [kN] at [mm] | ruptured by 20 mm / end (first at mm) | mean KE [J] | unbalanced ratio at start | porosity start -> least (at mm) -> end | wall [s]")
    for arg in args:
        label, run = arg.split("=", 1) if "=" in arg else (arg, arg)
        c = load(run + "/pullout.csv")
        s = json.load(open(run + "/summary.json"))
        d, f, b = c["displacement_mm"], c["force_kN"], c["broken_elements"]
        means = []
        for lo, hi in RANGES:
            v = [fi for di, fi in zip(d, f) if lo <= di < hi]
            # fewer than two rows: no range (a run stopped at 20 mm records 20.00000006)
            means.append("%.2f" % (sum(v) / len(v)) if len(v) > 1 else "-")
        to20 = [i for i in range(len(d)) if d[i] <= 20.01]
        pk = max(range(len(d)), key=lambda i: f[i])
        first = next((d[i] for i in range(len(d)) if b[i] > 0), None)
        por = c["porosity"]
        lo = min(range(len(d)), key=lambda i: por[i])
        print("%s | %.2e | %s | %.2f at %.1f | %d / %d (%s) | %.2e | %.3f | %.4f -> %.4f (%.1f) -> %.4f | %.0f" % (
            label, s["inertial_number"], " ".join(means), f[pk], d[pk], b[to20[-1]], b[-1],
            "-" if first is None else "%.1f" % first, sum(c["kinetic_energy_J"]) / len(d),
            c["unbalanced_ratio"][0], por[0], por[lo], d[lo], por[-1], s["wall_time_s"]))


if __name__ == "__main__":
    main(sys.argv[1:])
