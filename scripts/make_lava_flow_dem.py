#!/usr/bin/env python3
"""Writes the terrain of scenes/lava_flow.json (stdlib only, deterministic):
  scenes/data/lava_valley.asc  an ESRI ASCII grid: a 22-degree slope that eases into a plain, cut by a
                               shallow valley along x that leads the flow onto the boulder
Usage: make_lava_flow_dem.py [OUT_DIR]   (default: scenes/data next to this script's repository)"""
import math, os, sys

TOP, FOOT, DROP = -1.0, 2.4, 1.4      # m: the slope runs from x = TOP down to the plain at x = FOOT, DROP high
VALLEY_DEPTH, VALLEY_WIDTH = 0.18, 0.9  # m: the valley's depth at its axis (y = 0) and half width
CELL, X0, X1, HALF_Y = 0.05, -1.5, 6.0, 2.0


def height(x, y):
    u = min(1.0, max(0.0, (FOOT - x) / (FOOT - TOP)))
    slope = DROP * u * u * (3.0 - 2.0 * u)              # smoothstep: steepest mid-slope, flat at both ends
    w = min(1.0, abs(y) / VALLEY_WIDTH)
    valley = VALLEY_DEPTH * (w * w - 1.0) * min(1.0, u * 4.0 + 0.25)  # fades out on the plain
    return slope + valley + VALLEY_DEPTH


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "scenes", "data")
    os.makedirs(out, exist_ok=True)
    nx, ny = int(round((X1 - X0) / CELL)) + 1, int(round(2 * HALF_Y / CELL)) + 1
    lines = [f"ncols {nx}", f"nrows {ny}", f"xllcenter {X0:.3f}", f"yllcenter {-HALF_Y:.3f}", f"cellsize {CELL}",
             "NODATA_value -9999"]
    for row in range(ny):                   # ESRI order: the northern row first
        y = HALF_Y - row * CELL
        lines.append(" ".join(f"{height(X0 + col * CELL, y):.4f}" for col in range(nx)))
    path = os.path.join(out, "lava_valley.asc")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {nx}x{ny} DEM to {path}; valley floor at x = -0.6: {height(-0.6, 0):.4f} m, "
          f"at x = 1.3: {height(1.3, 0):.4f} m")


if __name__ == "__main__":
    main()
