#!/usr/bin/env python3
"""How far the ballast moved between two particle VTUs of coupled_pullout (or
prepare_sample): each clump's mean sphere height in REF and in each RUN, matched by
'clump_id', averaged per layer of its height in REF. Grid balls and block balls (spheres
smaller than --min-radius) are left out.

  python3 scripts/settlement_profile.py SAMPLE/sample_particles.vtu RUN/snapshots/particles_0.vtu [...]
      [--layer 0.05] [--min-radius 0.005]

Prints, per layer [z0, z0 + layer) of REF height, the clumps in it and their mean
vertical displacement [mm] (negative: down)."""
import argparse
import re


def clump_heights(path, min_radius):
    text = open(path).read()

    def array(name):
        m = re.search(r'Name="%s"[^>]*>(.*?)</DataArray>' % name, text, re.S)
        if not m:
            raise SystemExit("%s: no '%s' array (an ASCII particle VTU of this project?)" % (path, name))
        return m.group(1).split()

    m = re.search(r'<Points><DataArray[^>]*>(.*?)</DataArray>', text, re.S)
    if not m:
        raise SystemExit("%s: no points" % path)
    pts, ids, rad = m.group(1).split(), array("clump_id"), array("radius")
    zs = {}
    for k, i in enumerate(ids):
        if float(rad[k]) < min_radius:
            continue
        zs.setdefault(int(float(i)), []).append(float(pts[3 * k + 2]))
    return {i: sum(v) / len(v) for i, v in zs.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ref")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--layer", type=float, default=0.05, help="layer thickness [m]")
    ap.add_argument("--min-radius", type=float, default=0.005, help="smaller spheres are not ballast [m]")
    a = ap.parse_args()
    ref = clump_heights(a.ref, a.min_radius)
    for path in a.runs:
        now = clump_heights(path, a.min_radius)
        layers = {}
        for i, z0 in ref.items():
            if i in now:
                layers.setdefault(int(z0 // a.layer), []).append(now[i] - z0)
        print(path)
        for k in sorted(layers):
            v = layers[k]
            print("  z %4.0f-%4.0f mm: %4d clumps, mean dz %+.2f mm" %
                  (1000 * k * a.layer, 1000 * (k + 1) * a.layer, len(v), 1000 * sum(v) / len(v)))


if __name__ == "__main__":
    main()
