#!/usr/bin/env python3
"""The porosity's turn (Chen, McDowell & Thom 2013, Fig. 13: "contracted until about 8 mm
and then dilated ... the displacement at the peak pull-out force is associated with the
maximum rate of dilation") over several coupled_pullout runs: one sample's sphere moves by
a clump entering or leaving it, so the model's own curve is the mean over samples.

    python3 scripts/porosity_ensemble.py RUN RUN ... [--png FILE]

RUN: a run's folder, or the prefix of its files as docs/pullout keeps them
(PREFIX_pullout.csv, PREFIX_summary.json).

Each run's pullout.csv (every porosity column: `porosity`, and `porosity_2`, ... of
Pull-out/more measurement spheres, described in its summary.json; the runs must share the
spheres and the record interval). For each sphere: per run, the porosity's change from the
start to its least and where, and where it dilates fastest (centred differences over
+-1 mm), against the run's peak force; then the same on the mean curve over the runs
(each curve relative to its own start: the samples' packings differ by more than their
turns), against the mean curve's peak. --png: the mean curves of every sphere (each run's
thin, the mean thick), one panel per sphere, drawn with gnuplot. Pure Python (no numpy), as
scripts/contact_zone.py.
"""
import csv
import json
import os
import subprocess
import sys


def dilation(d, phi):
    """The row of the least porosity, the rates of dilation d(phi)/d(d) by centred
    differences over +-1 mm of the record (rate[k] at row k + h), the row of the largest
    rate, and h (scripts/contact_zone.py reports its run's spheres by it too)."""
    step = (d[-1] - d[0]) / max(1, len(d) - 1)
    h = max(1, int(round(1.0 / step)))
    kmin = min(range(len(phi)), key=lambda k: phi[k])
    rate = [(phi[k + h] - phi[k - h]) / (d[k + h] - d[k - h]) for k in range(h, len(d) - h)]
    kr = max(range(len(rate)), key=lambda k: rate[k]) + h
    return kmin, rate, kr, h


def turn(d, phi):
    """least (change from the start, at), largest dilation rate over +-1 mm (rate, at)"""
    kmin, rate, kr, h = dilation(d, phi)
    return phi[kmin] - phi[0], d[kmin], rate[kr - h], d[kr]


def main():
    args = sys.argv[1:]
    png = None
    if '--png' in args:
        k = args.index('--png')
        png = args[k + 1]
        del args[k:k + 2]
    runs = [a.rstrip('/') for a in args]
    if not runs or any(a.startswith('-') for a in runs):
        sys.exit(__doc__)
    data = []
    for run in runs:
        # a run's folder, or the prefix of its files as docs/pullout keeps them
        sep = '/' if os.path.isdir(run) else '_'
        rows = list(csv.DictReader(open(run + sep + 'pullout.csv')))
        spheres = json.load(open(run + sep + 'summary.json')).get('more_measurement_spheres', [])
        data.append((rows, spheres))
    n = min(len(rows) for rows, _ in data)
    d = [float(r['displacement_mm']) for r in data[0][0][:n]]
    for rows, _ in data:
        if any(abs(float(r['displacement_mm']) - x) > 0.05 for r, x in zip(rows, d)):
            sys.exit('the runs are not recorded at the same displacements')
    labels = [('porosity', 'the first sphere (Preparation/measurement sphere)')]
    for m, s in enumerate(data[0][1]):
        labels.append(('porosity_%d' % (m + 2), 'sphere %d: centre %s m, R %g m' % (
            m + 2, ', '.join('%g' % c for c in s['centre_m']), s['radius_m'])))
    forces = [[float(r['force_kN']) for r in rows[:n]] for rows, _ in data]
    peaks = [d[max(range(n), key=lambda k: f[k])] for f in forces]
    mean_force = [sum(f[k] for f in forces) / len(forces) for k in range(n)]
    mean_peak = d[max(range(n), key=lambda k: mean_force[k])]
    print('%d runs to %.1f mm; peak force at %s mm; the mean curve peaks at %.1f mm (%.2f kN)' % (
        len(runs), d[-1], ', '.join('%.1f' % p for p in peaks), mean_peak, max(mean_force)))
    panels = []
    for column, label in labels:
        if any(column not in rows[0] for rows, _ in data):
            continue
        curves = [[float(r[column]) for r in rows[:n]] for rows, _ in data]
        panels.append((label, [[v - c[0] for v in c] for c in curves]))
        print('\n%s' % label)
        print('  run | start | least: change, at [mm] | largest dilation rate [/mm], at [mm] | peak at [mm]')
        for run, c, p in zip(runs, curves, peaks):
            dl, at, rate, rat = turn(d, c)
            print('  %s | %.4f | %+.4f, %.1f | %.2e, %.1f | %.1f' % (run, c[0], dl, at, rate, rat, p))
        mean = [sum(c[k] - c[0] for c in curves) / len(curves) for k in range(n)]
        dl, at, rate, rat = turn(d, mean)
        print('  mean of the %d (each from its start) | 0 | %+.4f, %.1f | %.2e, %.1f | %.1f' % (
            len(curves), dl, at, rate, rat, mean_peak))
    if png:
        draw(png, d, panels, mean_peak)


def draw(png, d, panels, mean_peak):
    """one panel per sphere: each run's change of porosity from its start, and their mean"""
    cols = 2 if len(panels) > 1 else 1
    rows = (len(panels) + cols - 1) // cols
    g = ['set terminal pngcairo size %d,%d' % (600 * cols, 380 * rows), "set output '%s'" % png,
         'set multiplot layout %d,%d' % (rows, cols)]
    for label, curves in panels:
        mean = [sum(c[k] for c in curves) / len(curves) for k in range(len(d))]
        g += ["set title '%s' noenhanced" % label, "set xlabel 'pull-out displacement [mm]'",
              "set ylabel 'porosity - its start [-]'", 'set grid', 'set key off',
              'set arrow 1 from %g, graph 0 to %g, graph 1 nohead dt 2' % (mean_peak, mean_peak),
              'plot ' + ', '.join(["'-' with lines lw 1 lc rgb '#999999'"] * len(curves) +
                                  ["'-' with lines lw 3 lc rgb '#c00000'"])]
        for c in curves + [mean]:
            g += ['%g %g' % (x, y) for x, y in zip(d, c)] + ['e']
    g.append('unset multiplot')
    subprocess.run(['gnuplot'], input='\n'.join(g) + '\n', text=True, check=True)


if __name__ == '__main__':
    main()
