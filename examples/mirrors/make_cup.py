#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# Writes the two halves of the "coffee cup" mirror ring of examples/mirrors/ (meshes/
# cup_far.obj: z >= 0, meshes/cup_near.obj: z <= 0): a cylinder of radius 1, height 0.6 on
# y = 0, split at x = 0 into two concave half-cylinders, 48 segments each, smooth vertex
# normals pointing at the axis (the mirror side), counter-clockwise seen from the axis.
# usage: make_cup.py [OUT_DIR]   (default: meshes next to this script)
import math
import os
import sys

RADIUS, HEIGHT, SEGMENTS = 1.0, 0.6, 48


def write_half(path, theta0):
    lines = ["# concave half-cylinder mirror (examples/mirrors/make_cup.py)"]
    for k in range(SEGMENTS + 1):
        t = theta0 + math.pi * k / SEGMENTS
        c, s = math.cos(t), math.sin(t)
        for y in (0.0, HEIGHT):
            lines.append(f"v {RADIUS * c:.9f} {y:.9f} {RADIUS * s:.9f}")
        lines.append(f"vn {-c:.9f} 0 {-s:.9f}")
    for k in range(SEGMENTS):
        a, d = 2 * k + 1, 2 * k + 2          # bottom, top at theta_k
        b, c = 2 * k + 3, 2 * k + 4          # bottom, top at theta_k+1
        na, nb = k + 1, k + 2
        lines.append(f"f {a}//{na} {b}//{nb} {c}//{nb}")
        lines.append(f"f {a}//{na} {c}//{nb} {d}//{na}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "meshes")
write_half(os.path.join(out, "cup_far.obj"), 0.0)          # theta in [0, pi]: z >= 0
write_half(os.path.join(out, "cup_near.obj"), math.pi)     # theta in [pi, 2 pi]: z <= 0
