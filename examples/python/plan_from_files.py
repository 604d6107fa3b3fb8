#!/usr/bin/env python3
"""Free space from SLAM files, a path through it, and a top view with matplotlib.

    python3 examples/python/plan_from_files.py POINTS TRAJECTORY [--out top_view.png]

POINTS is any map-point file navspace reads (PLY, PCD, xyz, ORB-SLAM, BAL, COLMAP) and TRAJECTORY
any trajectory (TUM, KITTI, xyz, COLMAP, BAL); `navspace demo-data --out DIR` writes the built-in
world as such files. Plans from the first pose to the pose farthest from it for a robot of radius
--robot-radius (default: a tenth of the map's local scale), and draws the regions, the kept
points, the trajectory and the path, looking down the map's estimated up.
"""
import argparse
import sys

import numpy as np

import navspace


def top_view_basis(up):
    """Two unit vectors spanning the plane perpendicular to `up` (the map's floor plan), seen
    from above: x and y for a z-up map."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = helper - helper.dot(up) * up
    e1 /= np.linalg.norm(e1)
    return np.stack([e1, np.cross(up, e1)])


def convex_hull_2d(points):
    """Counter-clockwise hull of 2-D points (Andrew's monotone chain)."""
    pts = np.unique(points, axis=0)
    if len(pts) < 3:
        return pts

    def half(seq):
        chain = []
        for p in seq:
            while len(chain) >= 2 and np.cross(chain[-1] - chain[-2], p - chain[-2]) <= 0:
                chain.pop()
            chain.append(p)
        return chain[:-1]

    return np.array(half(pts) + half(pts[::-1]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("points")
    parser.add_argument("trajectory")
    parser.add_argument("--unknown", default="occupied", choices=["occupied", "free"])
    parser.add_argument("--robot-radius", type=float, default=None)
    parser.add_argument("--out", default="top_view.png")
    args = parser.parse_args(argv)

    points = navspace.read_points(args.points)
    trajectory = navspace.read_trajectory(args.trajectory)
    m = navspace.build_free_space(points, trajectory, unknown=args.unknown)
    print(m.summary.splitlines()[-1])
    local = m.report["resolved"]["scale"]["local"]
    radius = 0.1 * local if args.robot_radius is None else args.robot_radius

    poses = trajectory.positions
    start = poses[0]
    goal = poses[np.argmax(np.linalg.norm(poses - start, axis=1))]
    graph = navspace.RegionGraph(m, robot_radius=radius)
    path = graph.plan(start, goal)
    print(f"path: {path.status}, {len(path.waypoints)} waypoints, length {path.length:.3f}, "
          f"{len(path.regions)} regions, robot radius {radius:.3g}")
    if path.solved:
        # Every piece lies in the union of the eroded regions (exact segment cover).
        assert graph.index.segment_inside(path.waypoints[:-1], path.waypoints[1:]).all()

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    basis = top_view_basis(m.up)
    fig, ax = plt.subplots(figsize=(8, 8))
    for region in m.regions:
        outline = convex_hull_2d(region.vertices @ basis.T)
        ax.add_patch(Polygon(outline, closed=True, facecolor="tab:blue", alpha=0.12,
                             edgecolor="tab:blue", linewidth=0.5))
    kept = m.obstacles @ basis.T
    ax.scatter(kept[:, 0], kept[:, 1], s=1, color="black", label="kept points")
    drive = poses @ basis.T
    ax.plot(drive[:, 0], drive[:, 1], color="tab:green", linewidth=1, label="trajectory")
    if path.solved:
        way = path.waypoints @ basis.T
        ax.plot(way[:, 0], way[:, 1], color="tab:red", linewidth=2, marker="o", markersize=3,
                label=f"path ({path.length:.2f})")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.legend(loc="upper right")
    ax.set_title(f"{len(m)} certified regions, {len(m.obstacles)} kept points")
    fig.savefig(args.out, dpi=120, bbox_inches="tight")
    print(f"wrote {args.out}")
    return 0 if path.solved else 1


if __name__ == "__main__":
    sys.exit(main())
