#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes a 1-to-4 midpoint subdivision of a triangle OBJ (positions and vertex normals).

Every triangle (a, b, c) becomes (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca) with
shared edge midpoints; a midpoint's normal is the normalized mean of its end normals
(positions stay on the flat triangles, so the shape and the shading differ only by the
finer interpolation). Used to make the 20k+ triangle sheet of the solver benchmarks
(issue 10) from tests/data/meshes/plane7k.obj:
    tests/bench/subdivide_obj.py tests/data/meshes/plane7k.obj /tmp/plane28k.obj
"""
import math
import sys


def parse(path):
    pos, nrm, faces = [], [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                pos.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "vn":
                nrm.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "f":
                corners = []
                for c in t[1:]:
                    parts = c.split("/")
                    vi = int(parts[0]) - 1
                    ni = int(parts[2]) - 1 if len(parts) > 2 and parts[2] else None
                    corners.append((vi, ni))
                for k in range(1, len(corners) - 1):  # fan-triangulate polygons
                    faces.append((corners[0], corners[k], corners[k + 1]))
    return pos, nrm, faces


def unit(n):
    length = math.sqrt(sum(x * x for x in n))
    return tuple(x / length for x in n) if length > 0 else n


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: subdivide_obj.py IN.obj OUT.obj")
    pos, nrm, faces = parse(sys.argv[1])
    if any(c[1] is None for f in faces for c in f):
        sys.exit("subdivide_obj.py: every face corner needs a vertex normal (v//vn)")
    out_v, out_n, index, out_f = [], [], {}, []

    def corner(key, p, n):
        if key not in index:
            index[key] = len(out_v)
            out_v.append(p)
            out_n.append(unit(n))
        return index[key]

    def vertex(c):
        return corner(("v", c[0], c[1]), pos[c[0]], nrm[c[1]])

    def midpoint(a, b):
        key = ("m",) + tuple(sorted((a, b)))
        p = tuple(0.5 * (x + y) for x, y in zip(pos[a[0]], pos[b[0]]))
        n = tuple(0.5 * (x + y) for x, y in zip(nrm[a[1]], nrm[b[1]]))
        return corner(key, p, n)

    for a, b, c in faces:
        ia, ib, ic = vertex(a), vertex(b), vertex(c)
        iab, ibc, ica = midpoint(a, b), midpoint(b, c), midpoint(c, a)
        out_f += [(ia, iab, ica), (iab, ib, ibc), (ica, ibc, ic), (iab, ibc, ica)]
    with open(sys.argv[2], "w") as f:
        f.write(f"# 1-to-4 subdivision of {sys.argv[1]} by tests/bench/subdivide_obj.py\n")
        for p in out_v:
            f.write("v %.9g %.9g %.9g\n" % p)
        for n in out_n:
            f.write("vn %.9g %.9g %.9g\n" % n)
        for t in out_f:
            f.write("f %d//%d %d//%d %d//%d\n" % tuple(i + 1 for i in t for _ in (0, 1)))
    print(f"{len(faces)} -> {len(out_f)} triangles, {len(out_v)} vertices")


if __name__ == "__main__":
    main()
