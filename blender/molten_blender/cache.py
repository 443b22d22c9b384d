"""What a cache directory holds, as playback sees it: the frames the manifest says were written
(never every file in the directory: a re-bake into a directory that held a longer cache leaves the
old frames behind), their particle files (PLY or VDB points, by the manifest's file names) and the
surface meshes of `molten mesh` (CACHE/mesh/surface_NNNN.ply, binary PLY with particle attributes
on the vertices). No bpy here: the functions take paths and return numpy arrays."""
import json
import os

import numpy as np

MESH_DIR = "mesh"


class CacheError(ValueError):
    """A cache that cannot be played back; the message names the path."""


class Manifest:
    """The written frames of a cache: frame number -> particle file (absolute path)."""

    def __init__(self, directory, data):
        self.directory = directory
        self.status = data.get("status", "?")
        self.format = data.get("format", "ply")
        self.frames_written = int(data.get("frames_written", 0))
        self.files = {}
        for entry in data.get("frames", []):
            frame = int(entry["frame"])
            if 1 <= frame <= self.frames_written:
                self.files[frame] = os.path.join(directory, entry["file"])

    def particle_file(self, frame):
        return self.files.get(frame)

    def surface_file(self, frame):
        """The frame's surface mesh, if one exists that is not older than the frame's particles
        (an older one was meshed from an earlier bake and does not match this cache)."""
        particles = self.files.get(frame)
        path = os.path.join(self.directory, MESH_DIR, f"surface_{frame:04d}.ply")
        if particles is None or not os.path.isfile(path) or not os.path.isfile(particles):
            return None
        return path if os.path.getmtime(path) >= os.path.getmtime(particles) else None


_manifests = {}  # directory -> (mtime_ns of manifest.json, Manifest): one JSON parse per change


def read_manifest(directory):
    """The cache's Manifest; CacheError naming the path if the directory or manifest is missing."""
    if not os.path.isdir(directory):
        raise CacheError(f"molten: cache directory {directory} does not exist")
    path = os.path.join(directory, "manifest.json")
    try:
        stamp = os.stat(path).st_mtime_ns
    except OSError:
        raise CacheError(f"molten: {path} not found (not a molten cache, or no frame baked yet)") from None
    cached = _manifests.get(directory)
    if cached and cached[0] == stamp:
        return cached[1]
    try:
        with open(path) as f:
            manifest = Manifest(directory, json.load(f))
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise CacheError(f"molten: {path}: unreadable manifest ({e})") from None
    _manifests[directory] = (stamp, manifest)
    return manifest


_PLY_TYPES = {"float": "<f4", "float32": "<f4", "uint": "<u4", "uint32": "<u4", "int": "<i4", "int32": "<i4",
              "uchar": "u1", "uint8": "u1", "double": "<f8", "float64": "<f8"}


def _parse_header(path, header):
    lines = header.decode("ascii", "replace").splitlines()
    if not lines or lines[0] != "ply" or "format binary_little_endian 1.0" not in lines:
        raise CacheError(f"molten: {path}: not a binary little-endian PLY")
    elements, current = [], None
    for line in lines:
        words = line.split()
        if words[:1] == ["element"]:
            try:
                current = (words[1], int(words[2]), [])
            except (IndexError, ValueError):
                raise CacheError(f"molten: {path}: malformed PLY header line {line!r}") from None
            elements.append(current)
        elif words[:1] == ["property"] and current is not None:
            current[2].append(words[1:])
    return elements


def read_surface_mesh(path):
    """A `molten mesh` surface: (vertices (N, 3) float32, triangles (M, 3) uint32,
    {attribute name: (N,) float32}) from the binary PLY described in docs/meshing.md."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    if end < 0:
        raise CacheError(f"molten: {path}: no PLY header")
    elements = dict((name, (count, props)) for name, count, props in _parse_header(path, data[:end]))
    if "vertex" not in elements or "face" not in elements:
        raise CacheError(f"molten: {path}: needs 'vertex' and 'face' elements")
    nv, vprops = elements["vertex"]
    nf, fprops = elements["face"]
    if any(len(p) != 2 or p[0] not in _PLY_TYPES for p in vprops):
        raise CacheError(f"molten: {path}: vertex properties must be scalars")
    if fprops != [["list", "uchar", "uint", "vertex_indices"]]:
        raise CacheError(f"molten: {path}: faces must be 'property list uchar uint vertex_indices'")
    vtype = np.dtype([(name, _PLY_TYPES[t]) for t, name in vprops])
    body = end + len(b"end_header\n")
    ftype = np.dtype([("n", "u1"), ("i", "<u4", 3)])
    if len(data) < body + nv * vtype.itemsize + nf * ftype.itemsize:
        raise CacheError(f"molten: {path}: truncated ({nv} vertices, {nf} faces announced)")
    verts = np.frombuffer(data, vtype, nv, body)
    faces = np.frombuffer(data, ftype, nf, body + nv * vtype.itemsize)
    if nf and not np.all(faces["n"] == 3):
        raise CacheError(f"molten: {path}: faces must be triangles")
    if nf and int(faces["i"].max()) >= nv:  # Blender would index past its vertices
        raise CacheError(f"molten: {path}: a face names vertex {int(faces['i'].max())} of {nv}")
    xyz = np.stack([verts["x"], verts["y"], verts["z"]], axis=1).astype(np.float32)
    attributes = {name: verts[name].astype(np.float32) for _, name in vprops if name not in ("x", "y", "z")}
    return xyz, np.ascontiguousarray(faces["i"]), attributes
