#!/usr/bin/env python3
"""Draws an occupancy grid written by `navspace export --format occupancy-grid` as map_server
reads it (free white, occupied black, unknown grey), in map units, with the trajectory on top.

    python3 examples/python/show_grid.py EXPORT_DIR/map.yaml [--map MAP_DIR] [--out grid.png]

Reads the YAML and PGM the way ROS map_server does (no navspace involved), so what it shows is
what Nav2 or move_base would load. --map adds the map's trajectory, taken into the grid frame
(EXPORT_DIR/map.json's rotation).
"""
import argparse
import json
import pathlib
import sys

import numpy as np


def read_map_server(yaml_path):
    keys = {}
    for line in pathlib.Path(yaml_path).read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            key, value = line.split(":", 1)
            keys[key.strip()] = value.strip()
    raw = (pathlib.Path(yaml_path).parent / keys["image"]).read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:  # magic, width, height, maxval; comments skipped
        while raw[pos:pos + 1].isspace():
            pos += 1
        if raw[pos:pos + 1] == b"#":
            pos = raw.index(b"\n", pos) + 1
            continue
        end = pos
        while not raw[end:end + 1].isspace():
            end += 1
        fields.append(raw[pos:end])
        pos = end
    assert fields[0] == b"P5", "binary PGM expected"
    width, height = int(fields[1]), int(fields[2])
    image = np.frombuffer(raw[pos + 1:pos + 1 + width * height], dtype=np.uint8)
    image = image.reshape(height, width)
    p = (255.0 - image) / 255.0 if keys["negate"] == "0" else image / 255.0
    occupancy = np.where(p > float(keys["occupied_thresh"]), 100,
                         np.where(p < float(keys["free_thresh"]), 0, -1))
    origin = [float(v) for v in keys["origin"].strip("[]").split(",")]
    return occupancy[::-1], float(keys["resolution"]), origin  # row 0: the lowest y


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("yaml")
    parser.add_argument("--map", help="the map folder, for its trajectory")
    parser.add_argument("--out", default="grid.png")
    args = parser.parse_args(argv)
    grid, resolution, origin = read_map_server(args.yaml)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shade = np.select([grid == 0, grid == 100], [1.0, 0.0], 0.8)
    extent = [origin[0], origin[0] + grid.shape[1] * resolution,
              origin[1], origin[1] + grid.shape[0] * resolution]
    fig, ax = plt.subplots(figsize=(8, 8))
    ax.imshow(shade, cmap="gray", vmin=0, vmax=1, origin="lower", extent=extent,
              interpolation="nearest")
    if args.map:
        import navspace
        m = navspace.load_map(args.map)
        side = json.loads(pathlib.Path(args.yaml).with_suffix(".json").read_text())
        drive = m.trajectory.positions @ np.array(side["rotation"]).T
        ax.plot(drive[:, 0], drive[:, 1], color="tab:green", linewidth=1, label="trajectory")
        ax.legend(loc="upper right")
    free, occupied = int((grid == 0).sum()), int((grid == 100).sum())
    ax.set_title(f"{grid.shape[1]} x {grid.shape[0]} cells of {resolution:.3g}: "
                 f"{free} free, {occupied} occupied, {grid.size - free - occupied} unknown")
    fig.savefig(args.out, dpi=110, bbox_inches="tight")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
