#!/usr/bin/env python3
"""The paper's DEM findings (Chen, McDowell & Thom 2013, sec. 3.3, Figs. 13-14) measured
on a coupled_pullout run's outputs: where the pull's strong contacts are, whether the
ballast bears on the transverse ribs, and where the peak force falls on the porosity curve.

    python3 scripts/contact_zone.py RUN_DIR [--strong 2.0] [--band 0.1]

Reads RUN_DIR/pullout.csv, summary.json and the snapshots (snapshots/contacts_K.vtu,
the ballast's contact network with force magnitudes; snapshots/grid_K.vtu, the FE grid as
deal.II writes it, or the bonded grid's balls and bonds) at the displacements of
contacts.pvd. Pure Python (no numpy), so it runs wherever the app does.

1. Porosity (Fig. 13: "contracted until about 8 mm and then dilated ... the displacement
   at the peak pull-out force is associated with the maximum rate of dilation"): the
   least porosity and where, the largest rate of dilation d(porosity)/d(displacement)
   (centred differences over +-1 mm of the record) and where, against the peak; the same
   in each of the run's more measurement spheres (Pull-out/more measurement spheres).
2. The reinforced zone (Fig. 14: "strong contact forces in the vicinity of the geogrid
   ... a range of about 10 cm thickness either side"): in each snapshot, the contacts
   whose force exceeds `strong` times the snapshot's mean ("strong"), and the share of
   them whose midpoint lies within `band` of the grid's height, against that share for
   all contacts (a share above the all-contacts one means the strong forces gather
   there); and the pull's own contact forces: the mean force per 50 mm layer less the
   same layer's mean at the pull's start (the overburden's part), from the floor up to
   the highest contact at the start.
3. Arching around the transverse ribs ("the clump ballast particles arch around each
   transverse rib"): the transverse ribs' y in each snapshot (the FE grid's elements or
   the bonded grid's bonds that run along x, grouped by y), and the strong contacts
   within `band` of the grid in the half pitch in front of each rib (towards the clamp,
   +y, where the rib pushes the ballast) against the half pitch behind it; and the load
   each transverse rib takes off the grid: the tension of the longitudinal ribs summed
   across the grid at the section half a pitch in front of the rib, less that half a pitch
   behind it (the FE elements' axial force, or the bonded grid's LD bonds' normal force;
   the rib's bearing and the friction on the longitudinal rib between the two sections).
   The grid ends at its back rib (no tension behind it) and at its front rib, the clamped
   row, whose tension is the pull force; so the loads add up to the pull force. Back
   (the grid's far end) to front, and the share of the back two ribs ("the arching is
   concentrated on the back two transverse ribs after approximately 50 mm") against
   their share if the ribs in the ballast (behind its farthest contact towards the slot)
   took the pull evenly.
4. The sample's volume (Fig. 13's contraction and dilation at the scale of the sample):
   the surcharge block's height (pullout.csv's block_z_m, the top of the upper half), its
   least value and where, its largest rate of rise (least-squares slope over +-2 mm) and
   where, and its mean rate of rise before and after the peak.
"""
import csv
import json
import re
import sys

from grid_shape import data_array, triples
from porosity_ensemble import dilation


def read_pvd(path):
    out = []
    for m in re.finditer(r'timestep="([^"]+)"[^>]*file="([^"]+)"', open(path).read()):
        out.append((float(m.group(1)), m.group(2)))
    return out


def read_lines_vtu(path, arrays):
    """Points (list of (x, y, z)), line cells (pairs of point indices) and the named arrays
    one value per cell (None where the file has none), by grid_shape.py's reader: a point
    array (deal.II writes its cell data on each patch's vertices) at each cell's first
    point. deal.II writes the FE grid's reference points and its 'displacement' field:
    the points returned are where the grid is (reference plus displacement)."""
    text = open(path).read()
    points = [tuple(p) for p in triples(data_array(text, None, path))]
    u = data_array(text, 'displacement', path)
    if u is not None and data_array(text, 'kind', path) is not None:
        points = [tuple(a + b for a, b in zip(p, q)) for p, q in zip(points, triples(u))]
    conn = [int(c) for c in data_array(text, 'connectivity', path)]
    offs = [int(o) for o in data_array(text, 'offsets', path)]
    cells = [conn[a:b] for a, b in zip([0] + offs[:-1], offs)]
    named = {}
    for name in arrays:
        values = data_array(text, name, path)
        if values is not None:
            at = text.index('Name="%s"' % name)
            if text.rfind('<PointData', 0, at) > text.rfind('<CellData', 0, at):
                values = [values[c[0]] for c in cells]
        named[name] = values
    return points, cells, named


def bond_types(named):
    """A bonded grid's bond types as integers (None for an FE grid, which has none)."""
    types = named.get('bond_type')
    return None if types is None else [int(round(t)) for t in types]


def transverse_ribs(points, cells, named, pitch_hint=0.03):
    """The y of each transverse rib: cells that run along x, grouped by their mid y (of a
    bonded grid only its TD bonds, type 1: the bonds across a rib's rows run along x too)."""
    ys = []
    types = bond_types(named)
    for k, c in enumerate(cells):
        if len(c) != 2 or (types is not None and types[k] != 1):
            continue
        a, b = points[c[0]], points[c[1]]
        dx, dy = abs(b[0] - a[0]), abs(b[1] - a[1])
        if dx > 3 * dy and dx > 0:
            ys.append(0.5 * (a[1] + b[1]))
    ys.sort()
    groups = []
    for y in ys:
        if groups and y - groups[-1][-1] < pitch_hint:
            groups[-1].append(y)
        else:
            groups.append([y])
    return [sum(g) / len(g) for g in groups if len(g) >= 3]


def section_tension(points, cells, force, types, y):
    """The longitudinal ribs' tension summed across the grid at y [N]: every cell that runs
    along y (a bonded grid's LD bonds, type 0) and crosses it."""
    t = 0.0
    for k, c in enumerate(cells):
        if len(c) != 2 or (types is not None and types[k] != 0):
            continue
        a, b = points[c[0]], points[c[1]]
        if abs(b[1] - a[1]) > 3 * abs(b[0] - a[0]) and min(a[1], b[1]) <= y < max(a[1], b[1]):
            t += force[k]
    return t


def rib_loads(grid, ribs, pull):
    """The load each transverse rib takes [N], back (lowest y) to front: the tension half
    a pitch in front of it less half a pitch behind it; none behind the back rib, the pull
    force `pull` [N] at the front one (the clamped row)."""
    points, cells, named = grid
    force = named.get('axial_force_N')
    if force is None:
        force = named.get('bond_normal_force')
    types = bond_types(named)
    if force is None or len(ribs) < 2:
        return None
    mids = [0.5 * (a + b) for a, b in zip(ribs, ribs[1:])]
    t = [0.0] + [section_tension(points, cells, force, types, y) for y in mids] + [pull]
    return [t[r + 1] - t[r] for r in range(len(ribs))]


def block_rise(d, z, kp, half=2.0):
    """The surcharge block's height less its height at the pull's start [mm]: its least
    value and where, its largest least-squares slope over +-half mm and where, and its mean
    slope before and after the peak (index kp)."""
    dz = [1e3 * (v - z[0]) for v in z]
    kmin = min(range(len(dz)), key=lambda k: dz[k])
    best = None
    for i in range(len(d)):
        if d[i] < d[0] + half or d[i] > d[-1] - half:
            continue
        js = [j for j in range(len(d)) if abs(d[j] - d[i]) <= half]
        mx = sum(d[j] for j in js) / len(js)
        mz = sum(dz[j] for j in js) / len(js)
        sxx = sum((d[j] - mx) ** 2 for j in js)
        if sxx > 0:
            slope = sum((d[j] - mx) * (dz[j] - mz) for j in js) / sxx
            if best is None or slope > best[0]:
                best = (slope, d[i])
    before = (dz[kp] - dz[kmin]) / (d[kp] - d[kmin]) if d[kp] > d[kmin] else float('nan')
    after = (dz[-1] - dz[kp]) / (d[-1] - d[kp]) if d[-1] > d[kp] else float('nan')
    return dz[kmin], d[kmin], best, before, after, dz[-1]


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith('-'):
        sys.exit(__doc__)
    run = args[0].rstrip('/')
    strong_factor = float(args[args.index('--strong') + 1]) if '--strong' in args else 2.0
    band = float(args[args.index('--band') + 1]) if '--band' in args else 0.1
    summary = json.load(open(run + '/summary.json'))
    zg = summary['grid_height_m']
    rows = list(csv.DictReader(open(run + '/pullout.csv')))
    d = [float(r['displacement_mm']) for r in rows]
    f = [float(r['force_kN']) for r in rows]
    kp = max(range(len(f)), key=lambda k: f[k])
    print('%s: %s, %s grid, surcharge %g kN' % (run, summary['product'], summary['grid_model'], summary['surcharge_kN']))

    def porosity_turn(label, phi):
        kmin, rate, kr, h = dilation(d, phi)
        print('%s: %.4f at the start, least %.4f at %.1f mm (contraction to there), largest dilation rate '
              '%.2e /mm at %.1f mm; peak force %.2f kN at %.1f mm' % (label, phi[0], phi[kmin], d[kmin], rate[kr - h], d[kr], f[kp], d[kp]))
        if kp > 0:
            print('  at the peak: dilation rate %.2e /mm (%s)' % (
                rate[min(max(kp - h, 0), len(rate) - 1)], 'dilating' if rate[min(max(kp - h, 0), len(rate) - 1)] > 0 else 'contracting'))

    porosity_turn('porosity', [float(r['porosity']) for r in rows])
    # the more measurement spheres (Pull-out/more measurement spheres), each the same way
    for m, sphere in enumerate(summary.get('more_measurement_spheres', [])):
        column = 'porosity_%d' % (m + 2)
        if column in rows[0]:
            porosity_turn('porosity in sphere %d (centre %s m, R %g m)' % (
                m + 2, ', '.join('%g' % c for c in sphere['centre_m']), sphere['radius_m']),
                [float(r[column]) for r in rows])
    if 'block_z_m' in rows[0] and rows[0]['block_z_m'] not in ('', 'nan'):
        zmin, dmin, best, before, after, zend = block_rise(d, [float(r['block_z_m']) for r in rows], kp)
        print('the sample (the surcharge block\'s rise): least %+.2f mm at %.1f mm (contraction to there), '
              '%+.2f mm at the end; largest rate of rise %s; mean rate %.3f mm/mm from the least to the peak, '
              '%.3f after it' % (zmin, dmin, zend, '%.3f mm/mm at %.1f mm' % best if best else '-', before, after))

    snaps = read_pvd(run + '/contacts.pvd')
    grids = dict(read_pvd(run + '/grid.pvd'))
    base_layers = None
    layer = 0.05
    print('\nstrong contacts (force > %.1f x the mean) within %.0f mm of the grid (z = %.0f mm):' % (strong_factor, band * 1e3, zg * 1e3))
    print('  d [mm] | contacts | mean force [N] | strong | share of strong within | share of all within | '
          'front / behind of the transverse ribs (strong, within) | strong in front per rib, back to front')
    loads_txt = []
    for disp, file in snaps:
        pts, cells, named = read_lines_vtu(run + '/' + file, ['force_magnitude'])
        gfile = grids.get(disp)
        grid = read_lines_vtu(run + '/' + gfile, ['bond_type', 'axial_force_N', 'bond_normal_force']) if gfile else None
        fm = named['force_magnitude']
        if grid and grid[2]['bond_type'] is not None:
            # a bonded grid's balls are particles too: only the ballast's contacts with
            # each other (neither end a grid ball's centre)
            balls = set((round(x, 9), round(y, 9), round(z, 9)) for x, y, z in grid[0])
            ends = lambda q: (round(q[0], 9), round(q[1], 9), round(q[2], 9))
            keep = [k for k, c in enumerate(cells) if ends(pts[c[0]]) not in balls and ends(pts[c[1]]) not in balls]
            cells = [cells[k] for k in keep]
            fm = [fm[k] for k in keep]
        mid = [tuple(0.5 * (pts[c[0]][i] + pts[c[1]][i]) for i in range(3)) for c in cells]
        n = len(fm)
        mean = sum(fm) / n
        strong = [k for k in range(n) if fm[k] > strong_factor * mean]
        near = lambda k: abs(mid[k][2] - zg) <= band
        s_in = sum(1 for k in strong if near(k)) / max(1, len(strong))
        a_in = sum(1 for k in range(n) if near(k)) / n
        # the mean force per layer, from the floor
        if base_layers is None:  # the layers up to the highest contact of the pull's start
            nl = int(max(m[2] for m in mid) / layer) + 1
        sums, counts = [0.0] * nl, [0] * nl
        for k in range(n):
            j = min(nl - 1, max(0, int(mid[k][2] / layer)))
            sums[j] += fm[k]
            counts[j] += 1
        means = [sums[j] / counts[j] if counts[j] else 0.0 for j in range(nl)]
        if base_layers is None:
            base_layers = means
        ribs_txt, fb_txt = '-', '-'
        if grid:
            ribs = transverse_ribs(*grid)
            if disp == snaps[0][0]:
                print('  transverse ribs at y [mm]: ' + ' '.join('%.0f' % (1e3 * y) for y in ribs))
            if len(ribs) >= 2:
                pitch = min(b - a for a, b in zip(ribs, ribs[1:]))
                front = [0] * len(ribs)
                behind = [0] * len(ribs)
                for k in strong:
                    if not near(k):
                        continue
                    y = mid[k][1]
                    for r, yr in enumerate(ribs):
                        if yr < y <= yr + 0.5 * pitch:
                            front[r] += 1
                        elif yr - 0.5 * pitch < y <= yr:
                            behind[r] += 1
                fb_txt = '%d / %d' % (sum(front), sum(behind))
                ribs_txt = ' '.join(str(x) for x in front)
                ks = min(range(len(d)), key=lambda j: abs(d[j] - disp))
                per_rib = rib_loads(grid, ribs, 1e3 * f[ks])
                if per_rib:
                    ballast_front = max(m[1] for m in mid)
                    inside = sum(1 for y in ribs if y < ballast_front)
                    loads_txt.append('  %5.1f | %.3f | %s | %s | %d, %.2f' % (
                        disp, f[ks], ' '.join('%.0f' % x for x in per_rib),
                        '%.2f' % ((per_rib[0] + per_rib[1]) / (1e3 * f[ks])) if abs(f[ks]) > 1e-9 else '-',
                        inside, 2.0 / max(2, inside)))
        print('  %5.1f | %d | %.1f | %d | %.2f | %.2f | %s | %s' % (disp, n, mean, len(strong), s_in, a_in, fb_txt, ribs_txt))
        if disp > 0:
            print('         the pull\'s part of the mean force per 50 mm layer, floor up [N]: ' +
                  ' '.join('%+.1f' % (m - b) for m, b in zip(means, base_layers)) +
                  '  (grid in layer %d)' % (int(zg / layer) + 1))
    if loads_txt:
        print('\nthe load each transverse rib takes (the tension half a pitch in front of it less half a pitch behind):')
        print('  d [mm] | pull force [kN] | per rib, back to front (the front one the clamped row) [N] | share of the back two'
              ' | ribs in the ballast, the back two\'s even share')
        print('\n'.join(loads_txt))


if __name__ == '__main__':
    main()
