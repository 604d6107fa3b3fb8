#!/usr/bin/env python3
"""Writes the fuzzers' seed inputs into fuzz/corpus/<target>/seed_*: small valid files of every
format, from the built-in world (via `navspace demo-data`) and by hand, plus the edge cases the
readers must refuse. Deterministic; rerun after a format changes. Usage:
    fuzz/make_seeds.py path/to/navspace
Python 3 standard library only."""
import os
import struct
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
navspace = sys.argv[1]


def put(target, name, data):
    d = os.path.join(here, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def head_lines(path, n, skip_comments=False):
    out = []
    with open(path, "rb") as f:
        for line in f:
            if skip_comments and line.startswith(b"#"):
                continue
            out.append(line)
            if len(out) >= n:
                break
    return b"".join(out)


tmp = tempfile.mkdtemp()
subprocess.run([navspace, "demo-data", "--out", tmp], check=True, stdout=subprocess.DEVNULL)
pts = []
with open(os.path.join(tmp, "points.xyz")) as f:
    for line in f:
        if not line.startswith("#"):
            pts.append(tuple(float(v) for v in line.split()[:3]))
small = pts[::400][:12]

# PLY: ascii, binary little and big endian, float and double, with an extra element.
def ply(encoding, typ, points):
    fmt = {"float": "f", "double": "d"}[typ]
    end = "<" if encoding != "binary_big_endian" else ">"
    head = "ply\nformat %s 1.0\nelement vertex %d\nproperty %s x\nproperty %s y\nproperty %s z\n" \
           "property uchar red\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n" % (
               encoding, len(points), typ, typ, typ)
    if encoding == "ascii":
        return (head + "".join("%r %r %r 7\n" % p for p in points)).encode()
    return head.encode() + b"".join(struct.pack(end + fmt * 3 + "B", *p, 7) for p in points)

put("ply", "ascii", ply("ascii", "double", small))
put("ply", "binary_le", ply("binary_little_endian", "float", small))
put("ply", "binary_be", ply("binary_big_endian", "double", small))
put("points_auto", "ply", ply("binary_little_endian", "double", small))

# PCD: ascii, binary, binary_compressed (LZF with literal runs only, which is valid LZF).
def lzf_literal(data):
    out = bytearray()
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)

def pcd(kind, points):
    head = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n" \
           "TYPE F F F\nCOUNT 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n" % (
               len(points), len(points), kind)
    if kind == "ascii":
        return (head + "".join("%r %r %r\n" % p for p in points)).encode()
    if kind == "binary":
        return head.encode() + b"".join(struct.pack("<fff", *p) for p in points)
    # binary_compressed stores the fields one after the other (all x, then all y, then all z).
    raw = b"".join(struct.pack("<%df" % len(points), *[p[k] for p in points]) for k in range(3))
    comp = lzf_literal(raw)
    return head.encode() + struct.pack("<II", len(comp), len(raw)) + comp

for kind in ("ascii", "binary", "binary_compressed"):
    put("pcd", kind, pcd(kind, small))
put("points_auto", "pcd", pcd("ascii", small))

xyz = "# x y z\n" + "".join("%r, %r, %r\n" % p for p in small)
put("xyz", "plain", xyz)
put("xyz", "crlf", xyz.replace("\n", "\r\n"))
put("xyz", "cr", xyz.replace("\n", "\r"))
put("points_auto", "xyz", xyz)
put("xyz_trajectory", "plain", "".join("%r %r %r\n" % p for p in small))

orb = head_lines(os.path.join(tmp, "MapPointsInKeyFrames.txt"), 3)
put("orbslam", "demo", orb[:3000] + b"\n")
put("points_auto", "orbslam", orb[:3000] + b"\n")
put("orbslam", "hand", "1.0 1 2 3 4 5 6\n2.0 1 2 3 7 8 9 1 1 1\n3.0\n")

put("tum", "demo", head_lines(os.path.join(tmp, "trajectory_tum.txt"), 6))
put("trajectory_auto", "tum", head_lines(os.path.join(tmp, "trajectory_tum.txt"), 6))
put("kitti", "demo", head_lines(os.path.join(tmp, "trajectory_kitti.txt"), 6))
put("trajectory_auto", "kitti", head_lines(os.path.join(tmp, "trajectory_kitti.txt"), 6))

# BAL: 2 cameras, 3 points, 4 observations.
bal = ("2 3 4\n0 0 -1.5 2.25\n1 0 1 2\n0 1 3 4\n1 2 5 6\n" +
       "\n".join(["0.01", "0.02", "0.03", "1", "2", "3", "500", "0", "0"] * 2) + "\n" +
       "1 2 3\n4 5 6\n7 8 9\n")
put("bal", "hand", bal)
put("points_auto", "bal", bal)
put("trajectory_auto", "bal", bal)

colmap = os.path.join(tmp, "colmap")
put("colmap_points", "demo", head_lines(os.path.join(colmap, "points3D.txt"), 8))
put("points_auto", "colmap", head_lines(os.path.join(colmap, "points3D.txt"), 8))
put("colmap_images", "demo", head_lines(os.path.join(colmap, "images.txt"), 12))
put("trajectory_auto", "colmap", head_lines(os.path.join(colmap, "images.txt"), 12))

# regions.json: a real map of the built-in world, cut to two regions.
import json
m = os.path.join(tmp, "map")
subprocess.run([navspace, "build", "--unknown", "free", "--out", m], check=True, stdout=subprocess.DEVNULL)
with open(os.path.join(m, "regions.json")) as f:
    regions = json.load(f)
regions["regions"] = regions["regions"][:2]
regions["adjacency"] = [[0, 1]]
regions["trajectory"] = regions["trajectory"][:3]
put("regions_json", "two_regions", json.dumps(regions))
for r in regions["regions"]:
    r.pop("vertices"); r.pop("triangles"); r.pop("ellipsoid")
put("regions_json", "bare", json.dumps(regions))

put("config", "build", "# options\n[build]\nseed-spacing = 0.5\nunknown = free\n\n[eval]\ncell = 0.5\n")
put("config", "toml", "[build]\n\"box-half-extent\" = 2\ndense = true\n[regulate]\nleaf = auto\n")

# The build: flags, pose count, poses, then points (int8 triples / 16).
def build_input(flags, poses, points):
    b = bytearray([flags, len(poses) - 2])
    for p in poses + points:
        b += struct.pack("bbb", *[max(-128, min(127, int(round(c * 16)))) for c in p])
    return bytes(b)

corridor_poses = [(x, 0.0, 1.0) for x in range(-3, 4)]
corridor = [(x / 2.0, y, z / 2.0) for x in range(-8, 9) for y in (-1.5, 1.5) for z in range(0, 5)]
corridor += [(x / 2.0, y / 2.0, z) for x in range(-8, 9) for y in range(-3, 4) for z in (0.0, 2.5)]
put("build", "corridor_free", build_input(1, corridor_poses, corridor))
put("build", "corridor_occupied", build_input(0, corridor_poses, corridor))
put("build", "demo_subset", build_input(1, [(p[0], p[1], p[2]) for p in pts[:1]] + [(0, 0, 1)], pts[::10][:1500]))
print("seeds written under", os.path.join(here, "corpus"))
