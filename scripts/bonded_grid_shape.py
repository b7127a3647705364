#!/usr/bin/env python3
"""The shape of a bonded-ball grid in the box, from a VTU the pull-out writes (sample_grid.vtu
or a snapshot grid_*.vtu of a bonded run: balls as points, bonds as cells with bond_type).

Prints what slack the grid starts its pull with:
  - the junctions' spacing: each junction block (balls joined by junction and Z bonds) by its
    centroid, neighbours one pitch apart along y (the pull) and along x, their distance over
    the pitch minus one (a grid shortened by draping reads negative);
  - the waviness of the central longitudinal rib (the LD balls within 4 mm of x = box centre):
    its path length over its length along y, minus one, and its height range.
usage: bonded_grid_shape.py GRID.vtu [pitch_m] [centre_x_m]   (SSLA30: 0.065, the box's 0.2)
Types as the pull-out writes them: 0 LD, 1 TD, 2 Z, 3 junction (add_bond_types).
"""
import math
import statistics as st
import sys


def array(text, name):
    start = text.index('<Points>') if name is None else text.index('Name="%s"' % name)
    d0 = text.index('<DataArray', start) if name is None else text.rindex('<DataArray', 0, start)
    if 'format="ascii"' not in text[d0:text.index('>', d0)]:
        sys.exit('bonded_grid_shape.py: %s is not an ASCII array (a bonded grid VTU is)' % (name or 'Points'))
    return text[text.index('>', d0) + 1:text.index('</DataArray>', d0)].split()


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    text = open(sys.argv[1]).read()
    pitch = float(sys.argv[2]) if len(sys.argv) > 2 else 0.065
    xc = float(sys.argv[3]) if len(sys.argv) > 3 else 0.2
    v = list(map(float, array(text, None)))
    pts = [v[k:k + 3] for k in range(0, len(v), 3)]
    con = list(map(int, array(text, 'connectivity')))
    types = list(map(int, array(text, 'bond_type')))
    parent = list(range(len(pts)))

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for k, t in enumerate(types):
        if t in (2, 3):
            a, b = root(con[2 * k]), root(con[2 * k + 1])
            if a != b:
                parent[a] = b
    blocks = {}
    for k, t in enumerate(types):
        if t in (2, 3):
            for q in (con[2 * k], con[2 * k + 1]):
                blocks.setdefault(root(q), set()).add(q)
    cen = [[st.mean(pts[i][c] for i in b) for c in range(3)] for b in blocks.values()]
    along, across = [], []
    for a in range(len(cen)):
        for b in range(a + 1, len(cen)):
            d = [cen[b][c] - cen[a][c] for c in range(3)]
            L = math.sqrt(sum(x * x for x in d))
            if abs(L - pitch) < 0.15 * pitch:
                (along if abs(d[1]) > abs(d[0]) else across).append(L / pitch - 1)
    print('junction blocks: %d' % len(cen))
    for name, e in (('along y (the pull)', along), ('along x', across)):
        if e:
            print('junction spacing %s: %d pairs, mean strain %+.4f, median %+.4f, least %+.4f'
                  % (name, len(e), st.mean(e), st.median(e), min(e)))
    rib = set()
    for k, t in enumerate(types):
        if t == 0:
            rib.update(q for q in (con[2 * k], con[2 * k + 1]) if abs(pts[q][0] - xc) < 0.004)
    bins = {}
    for i in rib:
        bins.setdefault(int(pts[i][1] * 500), []).append(pts[i][2])  # 2 mm bins along y
    prof = [(k / 500.0, st.mean(z)) for k, z in sorted(bins.items())]
    steps = [(b[0] - a[0], b[1] - a[1]) for a, b in zip(prof, prof[1:]) if b[0] - a[0] < 0.0041]  # within ribs
    if steps:
        path = sum(math.hypot(dy, dz) for dy, dz in steps)
        run = sum(dy for dy, _ in steps)
        print('central LD rib (x = %.3f m): %d balls, path / length - 1 = %+.4f, height %.1f .. %.1f mm'
              % (xc, len(rib), path / run - 1, 1000 * min(z for _, z in prof), 1000 * max(z for _, z in prof)))


if __name__ == '__main__':
    main()
