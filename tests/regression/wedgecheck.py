"""Shared checks of the wedge tests: reading summary.csv, ESRI ASCII grids and the inundation
probability recomputed independently from the variants' last frames (plyread)."""
import csv, json, math, os, struct

from plyread import read_ply


class Report:
    def __init__(self):
        self.passed = self.failed = 0

    def __call__(self, ok, what, detail=""):
        if ok:
            self.passed += 1
        else:
            self.failed += 1
        print(("ok   " if ok else "FAIL ") + what + ("" if ok else f": {detail}"))
        return ok


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_asc(path):
    """(header dict, rows from the south as lists of floats)."""
    lines = open(path).read().split("\n")
    header = {}
    k = 0
    while lines[k].split()[0].lower() in ("ncols", "nrows", "xllcenter", "yllcenter", "xllcorner", "yllcorner",
                                           "cellsize", "nodata_value"):
        key, value = lines[k].split()
        header[key.lower()] = float(value)
        k += 1
    values = [float(v) for line in lines[k:] for v in line.split()]
    nx, ny = int(header["ncols"]), int(header["nrows"])
    assert len(values) == nx * ny, f"{path}: {len(values)} values for {nx} x {ny}"
    rows = [values[r * nx:(r + 1) * nx] for r in range(ny)]
    rows.reverse()
    return header, rows


def bilinear(header, rows, x, y):
    nx, ny, cell = int(header["ncols"]), int(header["nrows"]), header["cellsize"]
    fx = min(max((x - header["xllcenter"]) / cell, 0.0), nx - 1.0)
    fy = min(max((y - header["yllcenter"]) / cell, 0.0), ny - 1.0)
    i, j = min(int(fx), nx - 2), min(int(fy), ny - 2)
    tx, ty = fx - i, fy - j
    return ((1 - tx) * (1 - ty) * rows[j][i] + tx * (1 - ty) * rows[j][i + 1] + (1 - tx) * ty * rows[j + 1][i]
            + tx * ty * rows[j + 1][i + 1])


def inundation(dem_path, caches, ground_spacings=3.0):
    """Fraction of the caches whose last frame has a particle within ground_spacings particle
    spacings above the DEM at each node (nearest node), as docs/wedges.md defines it."""
    header, rows = read_asc(dem_path)
    nx, ny, cell = int(header["ncols"]), int(header["nrows"]), header["cellsize"]
    counts = [[0] * nx for _ in range(ny)]
    for cache in caches:
        m = json.load(open(os.path.join(cache, "manifest.json")))
        spacing = m["scene"]["particle_spacing"]
        cols, _, _ = read_ply(os.path.join(cache, m["frames"][-1]["file"]))
        covered = set()
        for x, y, z in zip(cols["x"], cols["y"], cols["z"]):
            i = round((x - header["xllcenter"]) / cell)
            j = round((y - header["yllcenter"]) / cell)
            if 0 <= i < nx and 0 <= j < ny and z - bilinear(header, rows, x, y) <= ground_spacings * spacing:
                covered.add((i, j))
        for i, j in covered:
            counts[j][i] += 1
    return [[c / len(caches) for c in row] for row in counts]


def png_size(path):
    data = open(path, "rb").read(24)
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    return struct.unpack(">II", data[16:24])
