#!/usr/bin/env python3
"""Writes the data of scenes/volcano_vent.json (stdlib only, deterministic):
  scenes/data/volcano_cone.asc  an ESRI ASCII grid of a volcano cone, h = H (1 - r/R)^p on a plain
  scenes/data/boulder.obj       a low-poly boulder (a squashed icosahedron) to flow around
Usage: make_volcano_dem.py [OUT_DIR]   (default: scenes/data next to this script's repository)"""
import math, os, sys

HEIGHT, RADIUS, PROFILE = 1.6, 3.2, 1.3   # m, m, concavity of the flank profile
CELL, HALF = 0.1, 3.6                      # m: grid spacing, half width of the square grid
BOULDER_CENTRE, BOULDER_SIZE = (2.0, 0.05), (0.32, 0.28, 0.30)  # m (x, y) and semi-axes


def cone_height(x, y):
    r = math.hypot(x, y)
    return HEIGHT * max(0.0, 1.0 - r / RADIUS) ** PROFILE


def write_dem(path):
    n = int(round(2 * HALF / CELL)) + 1
    lines = [f"ncols {n}", f"nrows {n}", f"xllcenter {-HALF:.3f}", f"yllcenter {-HALF:.3f}",
             f"cellsize {CELL}", "NODATA_value -9999"]
    for row in range(n):                   # ESRI order: the northern row first
        y = HALF - row * CELL
        lines.append(" ".join(f"{cone_height(-HALF + col * CELL, y):.4f}" for col in range(n)))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return n


def icosahedron():
    t = (1.0 + math.sqrt(5.0)) / 2.0
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
         (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    return [tuple(c / math.sqrt(1 + t * t) for c in p) for p in v], f


def write_boulder(path):
    verts, faces = icosahedron()
    cx, cy = BOULDER_CENTRE
    cz = cone_height(cx, cy) + 0.4 * BOULDER_SIZE[2]   # partly sunk into the flank
    with open(path, "w") as f:
        f.write("# boulder for scenes/volcano_vent.json, written by scripts/make_volcano_dem.py\no boulder\n")
        for x, y, z in verts:
            f.write(f"v {cx + BOULDER_SIZE[0] * x:.5f} {cy + BOULDER_SIZE[1] * y:.5f} {cz + BOULDER_SIZE[2] * z:.5f}\n")
        for a, b, c in faces:
            f.write(f"f {a + 1} {b + 1} {c + 1}\n")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "scenes", "data")
    os.makedirs(out, exist_ok=True)
    n = write_dem(os.path.join(out, "volcano_cone.asc"))
    write_boulder(os.path.join(out, "boulder.obj"))
    print(f"wrote {n}x{n} DEM and boulder to {out}; vent ground height at x = 0.9: {cone_height(0.9, 0):.4f} m")


if __name__ == "__main__":
    main()
