#!/usr/bin/env python3
"""The shape of a grid in the pull-out box, from a grid VTU the pull-out writes (sample_grid.vtu or
a snapshot snapshots/grid_K.vtu), either grid model:
  - FE grid (deal.II's zlib-compressed VTU: reference points, the 'displacement' field, the cell
    field 'kind', 0 rib and 1 junction): a junction is the node where only junction elements meet;
  - bonded grid (ASCII VTU: balls as points, bonds as cells with 'bond_type', 0 LD, 1 TD, 2 Z,
    3 junction): a junction is a block of balls joined by junction and Z bonds, at its centroid.

Prints what slack the grid has:
  - the junctions' spacing: neighbours one pitch apart along y (the pull) and along x, their
    distance over the pitch minus one (a grid shortened by draping reads negative);
  - the central longitudinal rib (x = centre): its path length in the y-z plane over its length
    along y, minus one, and its height range (FE: through its nodes; bonded: its balls' mean
    height in 2 mm bins along y).
With --reference EARLIER.vtu (the same run's earlier snapshot, e.g. grid_0.vtu), also how far each
junction of the central column moved along y since then, rear to front, and the grid's stretch
(the front junction's move less the rear one's): where a pull's displacement went.

usage: grid_shape.py GRID.vtu [--pitch 0.065] [--centre-x 0.2] [--reference EARLIER.vtu]
"""
import argparse
import base64
import math
import statistics as st
import struct
import sys
import zlib


def fail(msg):
    sys.exit('grid_shape.py: ' + msg)


def data_array(text, name, path):
    """The values of the DataArray called name (None: the points), ASCII (as floats) or
    deal.II's zlib-compressed binary (in the array's own type)."""
    if name is None:
        if '<Points>' not in text:
            fail("'%s' has no <Points>: not a VTU unstructured grid" % path)
        d0 = text.index('<DataArray', text.index('<Points>'))
    else:
        key = 'Name="%s"' % name
        if key not in text:
            return None
        d0 = text.rindex('<DataArray', 0, text.index(key))
    head = text[d0:text.index('>', d0)]
    body = text[text.index('>', d0) + 1:text.index('</DataArray>', d0)].strip()
    if 'format="ascii"' in head:
        return [float(x) for x in body.split()]
    if 'format="binary"' not in head or 'vtkZLibDataCompressor' not in text[:1000]:
        fail("'%s': array %s is neither ASCII nor zlib-compressed binary" % (path, name or 'Points'))
    # zlib-compressed VTU: a header of (blocks, block size, last block size, compressed sizes...)
    # as UInt32, base64 on its own, then the compressed blocks, base64 together
    nblocks = struct.unpack('<I', base64.b64decode(body[:8])[:4])[0]
    hlen = ((4 * (3 + nblocks) + 2) // 3) * 4
    sizes = struct.unpack('<%dI' % (3 + nblocks), base64.b64decode(body[:hlen]))[3:]
    raw = base64.b64decode(body[hlen:])
    data, pos = b'', 0
    for s in sizes:
        data += zlib.decompress(raw[pos:pos + s])
        pos += s
    kind = head.split('type="')[1].split('"')[0]
    fmt = {'Float64': 'd', 'Float32': 'f', 'Int64': 'q', 'Int32': 'i', 'UInt32': 'I', 'UInt8': 'B'}.get(kind)
    if fmt is None:
        fail("'%s': array %s has type %s" % (path, name or 'Points', kind))
    return list(struct.unpack('<%d%s' % (len(data) // struct.calcsize(fmt), fmt), data))


def triples(v):
    return [v[k:k + 3] for k in range(0, len(v), 3)]


class Grid:
    """Junction positions (reference and current) and the central rib's profile of one VTU."""

    def __init__(self, path, centre_x):
        try:
            text = open(path).read()
        except OSError as e:
            fail("cannot read '%s': %s" % (path, e.strerror))
        pts = triples(data_array(text, None, path))
        if data_array(text, 'bond_type', path) is not None:
            self.model = 'bonded'
            self._bonded(text, path, pts, centre_x)
        elif data_array(text, 'displacement', path) is not None and data_array(text, 'kind', path) is not None:
            self.model = 'fem'
            self._fem(text, path, pts, centre_x)
        else:
            fail("'%s' is neither a bonded grid VTU (bond_type) nor an FE grid VTU (displacement, kind)" % path)

    def _bonded(self, text, path, pts, xc):
        con = [int(c) for c in data_array(text, 'connectivity', path)]
        types = [int(t) for t in data_array(text, 'bond_type', path)]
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
        # a ball's place is not kept between snapshots (the clumps are re-sorted), so a junction
        # has no reference position here: the displacements come from matching two files
        self.junctions = [[st.mean(pts[i][c] for i in b) for c in range(3)] for b in blocks.values()]
        self.reference = None
        rib = set()
        for k, t in enumerate(types):
            if t == 0:
                rib.update(q for q in (con[2 * k], con[2 * k + 1]) if abs(pts[q][0] - xc) < 0.004)
        bins = {}
        for i in rib:
            bins.setdefault(int(pts[i][1] * 500), []).append(pts[i][2])  # 2 mm bins along y
        self.profile = [(k / 500.0, st.mean(z)) for k, z in sorted(bins.items())]
        self.profile_step = 0.0041  # bins farther apart straddle a junction gap
        self.rib_points = len(rib)

    def _fem(self, text, path, pts, xc):
        u = triples(data_array(text, 'displacement', path))
        kind = data_array(text, 'kind', path)
        if not (len(u) == len(kind) == len(pts)):
            fail("'%s': displacement, kind and points differ in length" % path)
        # deal.II writes each cell's vertices on their own: a node is the set of coincident points
        nodes = {}
        for p, d, k in zip(pts, u, kind):
            key = tuple(round(c, 6) for c in p)
            n = nodes.setdefault(key, [p, d, []])
            n[2].append(int(round(k)))
        cen = [n for n in nodes.values() if 0 not in n[2] and len(n[2]) >= 2]
        self.reference = [n[0] for n in cen]
        self.junctions = [[n[0][c] + n[1][c] for c in range(3)] for n in cen]
        rib = [n for n in nodes.values() if abs(n[0][0] - xc) < 1e-4]
        self.profile = sorted((n[0][1] + n[1][1], n[0][2] + n[1][2]) for n in rib)
        self.profile_step = 1.0  # FE nodes: the rib runs on through the junction nodes
        self.rib_points = len(rib)

    def column(self, xc, pitch):
        """Junctions of the central column, rear (least y) to front, as (reference or None, now)."""
        ref = self.reference or [None] * len(self.junctions)
        col = [(r, j) for r, j in zip(ref, self.junctions) if abs((r or j)[0] - xc) < 0.5 * pitch]
        return sorted(col, key=lambda rj: (rj[0] or rj[1])[1])


def spacing(junctions, pitch):
    along, across = [], []
    for a in range(len(junctions)):
        for b in range(a + 1, len(junctions)):
            d = [junctions[b][c] - junctions[a][c] for c in range(3)]
            L = math.sqrt(sum(x * x for x in d))
            if abs(L - pitch) < 0.15 * pitch:
                (along if abs(d[1]) > abs(d[0]) else across).append(L / pitch - 1)
    return along, across


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('grid')
    ap.add_argument('--pitch', type=float, default=0.065, help='junction pitch [m] (SSLA30: 0.065)')
    ap.add_argument('--centre-x', type=float, default=0.2, help='x of the central rib [m] (the box centre)')
    ap.add_argument('--reference', help='an earlier grid VTU of the same run')
    a = ap.parse_args()
    if not a.pitch > 0:
        fail('--pitch = %g: a pitch is a positive length in m' % a.pitch)
    g = Grid(a.grid, a.centre_x)
    print('%s grid, %d junctions' % (g.model, len(g.junctions)))
    along, across = spacing(g.junctions, a.pitch)
    for name, e in (('along y (the pull)', along), ('along x', across)):
        if e:
            print('junction spacing %s: %d pairs, mean strain %+.4f, median %+.4f, least %+.4f'
                  % (name, len(e), st.mean(e), st.median(e), min(e)))
    prof = g.profile
    steps = [(q[0] - p[0], q[1] - p[1]) for p, q in zip(prof, prof[1:]) if q[0] - p[0] < g.profile_step]
    if steps and sum(dy for dy, _ in steps) > 0:
        path = sum(math.hypot(dy, dz) for dy, dz in steps)
        run = sum(dy for dy, _ in steps)
        print('central LD rib (x = %.3f m): %d %s, path / length - 1 = %+.4f, height %.1f .. %.1f mm'
              % (a.centre_x, g.rib_points, 'balls' if g.model == 'bonded' else 'nodes', path / run - 1,
                 1000 * min(z for _, z in prof), 1000 * max(z for _, z in prof)))
    if a.reference:
        r = Grid(a.reference, a.centre_x)
        if r.model != g.model:
            fail("--reference '%s' is a %s grid, '%s' a %s one" % (a.reference, r.model, a.grid, g.model))
        now, then = g.column(a.centre_x, a.pitch), r.column(a.centre_x, a.pitch)
        if len(now) != len(then) or not now:
            fail('the central columns differ: %d junctions now, %d in the reference' % (len(now), len(then)))
        moves = [(t[1][1], n[1][1] - t[1][1]) for n, t in zip(now, then)]
        print('y move since the reference, rear to front (junction y [m]: move [mm]):')
        print('  ' + '  '.join('%.3f: %.2f' % (y, 1000 * m) for y, m in moves))
        print('grid stretch (front move - rear move): %.2f mm over %.3f m'
              % (1000 * (moves[-1][1] - moves[0][1]), moves[-1][0] - moves[0][0]))


if __name__ == '__main__':
    main()
