#!/usr/bin/env python3
"""How well a cached flow follows the steepest descent of a DEM (stdlib only).
For every particle present in frames k and k + STRIDE, the horizontal displacement d is compared
with the downhill direction -grad h (bilinear surface of the .asc grid) at the midpoint. Prints the
displacement-weighted mean cosine, the share of displacement within 30 degrees of downhill, and the
angle between the summed displacement and the summed downhill unit vectors.
Usage: measure_flow_descent.py CACHE_DIR DEM.asc [--stride N] [--min-move M] [--json]"""
import argparse, json, math, os, sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "regression"))
from plyread import read_ply  # noqa: E402


def read_asc(path):
    head, values = {}, []
    with open(path) as f:
        for line in f:
            words = line.split()
            if not words:
                continue
            try:
                float(words[0])
                values.extend(float(w) for w in words)
            except ValueError:
                head[words[0].lower()] = float(words[1])
    nx, ny, cell = int(head["ncols"]), int(head["nrows"]), head["cellsize"]
    x0 = head.get("xllcenter", head.get("xllcorner", 0.0) + 0.5 * cell)
    y0 = head.get("yllcenter", head.get("yllcorner", 0.0) + 0.5 * cell)
    rows = [values[r * nx:(r + 1) * nx] for r in range(ny)][::-1]  # south row first
    return rows, nx, ny, x0, y0, cell


def height(dem, x, y):
    """Bilinear height of the DEM at (x, y), clamped to the grid."""
    rows, nx, ny, x0, y0, cell = dem
    u, v = min(max((x - x0) / cell, 0.0), nx - 1.0), min(max((y - y0) / cell, 0.0), ny - 1.0)
    i, j = min(int(u), nx - 2), min(int(v), ny - 2)
    fx, fy = u - i, v - j
    return (rows[j][i] * (1 - fx) + rows[j][i + 1] * fx) * (1 - fy) + (rows[j + 1][i] * (1 - fx) + rows[j + 1][i + 1] * fx) * fy


def downhill(dem, x, y):
    rows, nx, ny, x0, y0, cell = dem
    u = min(max((x - x0) / cell, 0.0), nx - 1.0)
    v = min(max((y - y0) / cell, 0.0), ny - 1.0)
    i, j = min(int(u), nx - 2), min(int(v), ny - 2)
    fx, fy = u - i, v - j
    h00, h10, h01, h11 = rows[j][i], rows[j][i + 1], rows[j + 1][i], rows[j + 1][i + 1]
    gx = ((h10 - h00) * (1 - fy) + (h11 - h01) * fy) / cell
    gy = ((h01 - h00) * (1 - fx) + (h11 - h10) * fx) / cell
    return -gx, -gy


def frames(cache):
    names = sorted(n for n in os.listdir(cache) if n.startswith("frame_") and n.endswith(".ply"))
    for name in names:
        cols, count, _ = read_ply(os.path.join(cache, name))
        yield {int(cols["id"][k]): (cols["x"][k], cols["y"][k]) for k in range(count)}


def measure(cache, dem_path, stride=6, min_move=0.01):
    dem = read_asc(dem_path)
    history = list(frames(cache))
    weight = cos_sum = within = 0.0
    sum_d, sum_g, pairs = [0.0, 0.0], [0.0, 0.0], 0
    for a, b in zip(history, history[stride:]):
        for pid, (xa, ya) in a.items():
            if pid not in b:
                continue
            dx, dy = b[pid][0] - xa, b[pid][1] - ya
            move = math.hypot(dx, dy)
            gx, gy = downhill(dem, xa + 0.5 * dx, ya + 0.5 * dy)
            slope = math.hypot(gx, gy)
            if move < min_move or slope < 1e-6:
                continue
            c = (dx * gx + dy * gy) / (move * slope)
            weight += move
            cos_sum += move * c
            within += move if c > math.cos(math.radians(30)) else 0.0
            sum_d = [sum_d[0] + dx, sum_d[1] + dy]
            sum_g = [sum_g[0] + gx / slope * move, sum_g[1] + gy / slope * move]
            pairs += 1
    angle = math.degrees(math.atan2(sum_d[0] * sum_g[1] - sum_d[1] * sum_g[0], sum_d[0] * sum_g[0] + sum_d[1] * sum_g[1]))
    return {"pairs": pairs, "mean_cos": cos_sum / weight if weight else float("nan"),
            "within_30deg": within / weight if weight else float("nan"), "mean_direction_error_deg": abs(angle)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cache")
    ap.add_argument("dem")
    ap.add_argument("--stride", type=int, default=6, help="frames between compared positions")
    ap.add_argument("--min-move", type=float, default=0.01, help="ignore particles that moved less (m)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    m = measure(args.cache, args.dem, args.stride, args.min_move)
    if args.json:
        print(json.dumps(m))
    else:
        print(f"{m['pairs']} displacement pairs: displacement-weighted mean cos(d, -grad h) = {m['mean_cos']:.3f}, "
              f"{100 * m['within_30deg']:.1f} % within 30 deg of downhill, "
              f"summed direction off by {m['mean_direction_error_deg']:.1f} deg")


if __name__ == "__main__":
    main()
