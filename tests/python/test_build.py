"""The module against the C++ results: the same regions as `navspace build`, from the built-in world
and from the same world as plain files; map folders round trip; the incremental builder; the
evaluation as `navspace eval` computes it."""
import json

import numpy as np
import pytest

import navspace
from conftest import run_cli


def assert_same_regions(a, b, obstacles=True):
    assert len(a) == len(b)
    for ra, rb in zip(a.regions, b.regions):
        np.testing.assert_array_equal(ra.A, rb.A)
        np.testing.assert_array_equal(ra.b, rb.b)
        np.testing.assert_array_equal(ra.seed, rb.seed)
        np.testing.assert_array_equal(ra.ellipsoid.C, rb.ellipsoid.C)
    np.testing.assert_array_equal(a.adjacency, b.adjacency)
    if obstacles:
        np.testing.assert_array_equal(a.obstacles, b.obstacles)


def test_world_build_equals_cli(built, cli_map_dir):
    assert_same_regions(built, navspace.load_map(cli_map_dir))
    report = built.report
    cli_report = json.loads((cli_map_dir / "report.json").read_text())
    for section in ["counts", "certificate", "filters", "options", "resolved", "vertical",
                    "observed_free", "body_frame", "warnings"]:
        assert report[section] == cli_report[section], section
    assert report["inputs"] == {}
    assert "regions" in built.summary
    assert len(built) > 100
    assert all(r.certificate.certified for r in built.regions)


def test_regions_are_arrays_of_the_map(built):
    r = built.regions[0]
    assert r.A.shape == (len(r.b), 3) and r.A.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(r.A, axis=1), 1.0, rtol=1e-12)
    # The seed and the ellipsoid centre lie inside, every vertex on the boundary.
    assert r.contains(r.seed) and r.contains(r.ellipsoid.d)
    slack = r.A @ r.vertices.T - r.b[:, None]
    assert np.all(slack <= 1e-6) and np.allclose(slack.max(axis=0), 0.0, atol=1e-6)
    assert r.triangles.shape[1] == 3 and r.triangles.max() < len(r.vertices)
    # No kept point inside any region (the certificate, checked here in NumPy).
    for region in built.regions[::10]:
        inside = np.all(built.obstacles @ region.A.T <= region.b, axis=1)
        assert not inside.any()


def test_plain_files_build_equals_cli(demo_files, cli, tmp_path):
    pts = navspace.read_points(demo_files / "points.ply")
    traj = navspace.read_trajectory(demo_files / "trajectory_tum.txt")
    assert len(pts.observations) == 0 and traj.has_orientation.all()
    m = navspace.build_free_space(pts, traj)
    run_cli(cli, "build", "--points", demo_files / "points.ply", "--trajectory",
            demo_files / "trajectory_tum.txt", "--out", tmp_path)
    assert_same_regions(m, navspace.load_map(tmp_path))


def test_arrays_in_equal_readers(demo_files):
    pts = navspace.read_points(demo_files / "points.ply")
    traj = navspace.read_trajectory(demo_files / "trajectory_tum.txt")
    a = navspace.build_free_space(pts, traj, unknown="free")
    t2 = navspace.Trajectory(traj.positions, traj.quaternions, traj.timestamps)
    b = navspace.build_free_space(np.asarray(pts), t2, unknown="free")
    assert_same_regions(a, b)
    # Every reader: the same points from PLY, PCD and xyz; KITTI poses equal TUM's positions.
    for name in ["points.pcd", "points.xyz"]:
        np.testing.assert_allclose(navspace.read_points(demo_files / name).points, pts.points,
                                   rtol=0, atol=1e-6)
    kitti = navspace.read_trajectory(demo_files / "trajectory_kitti.txt")
    np.testing.assert_allclose(kitti.positions, traj.positions, atol=1e-6)
    orb = navspace.read_points(demo_files / "MapPointsInKeyFrames.txt")
    assert len(orb.observations) > 0
    bal = navspace.read_points(demo_files / "problem-bal.txt", format="bal")
    bal_poses = navspace.read_trajectory(demo_files / "problem-bal.txt")
    assert len(bal) > 0 and len(bal_poses) > 0
    # Both from one read: the same as the two readers.
    both_points, both_poses = navspace.read_map_with_poses(demo_files / "problem-bal.txt")
    np.testing.assert_array_equal(both_points.points, bal.points)
    np.testing.assert_array_equal(both_points.observations, bal.observations)
    np.testing.assert_array_equal(both_poses.positions, bal_poses.positions)
    with pytest.raises(navspace.InputError, match="holds no poses"):
        navspace.read_map_with_poses(demo_files / "points.xyz")
    colmap = navspace.read_points(demo_files / "colmap")
    assert len(colmap) > 0 and len(navspace.read_trajectory(demo_files / "colmap")) > 0


def test_options_as_keywords(world):
    m = navspace.build_free_space(world.points, world.trajectory, unknown="free",
                                  seed_spacing=1.0, filters={"swept_radius": 0.2},
                                  **{"inflation.margin": 0.02})
    opts = m.report["options"]
    assert opts["unknown"] == "free" and opts["seed_spacing"] == 1.0
    assert opts["filters"]["swept_radius"] == 0.2 and opts["inflation"]["margin"] == 0.02
    assert m.margin == 0.02
    # An options object and keywords: the keywords win, the object is left as it was.
    base = navspace.BuildOptions()
    base.seed_spacing = 2.0
    o = navspace.build_options(base, seed_spacing=1.5)
    assert o.seed_spacing == 1.5 and base.seed_spacing == 2.0
    assert "seed_spacing=1.5" in repr(o)


def test_save_and_load_round_trip(built, tmp_path):
    names = navspace.save_map(built, tmp_path / "map")
    assert "regions.json" in names
    loaded = navspace.load_map(str(tmp_path / "map"))
    assert_same_regions(built, loaded)
    assert loaded.to_json() == built.to_json()
    np.testing.assert_array_equal(loaded.up, built.up)
    np.testing.assert_array_equal(loaded.frontier_walls, built.frontier_walls)
    assert loaded.report is None
    # regions.json alone: the regions and adjacency, no obstacles (those are in obstacles.ply).
    again = navspace.FreeSpaceMap.from_json(built.to_json())
    assert_same_regions(built, again, obstacles=False)
    assert len(again.obstacles) == 0


def test_evaluate_equals_cli(built, world, cli, cli_map_dir):
    ours = navspace.evaluate(built, world.truth, samples=50000)
    run_cli(cli, "eval", "--map", cli_map_dir, "--samples", 50000)
    theirs = json.loads((cli_map_dir / "eval.json").read_text())
    assert ours["volume"]["coverage"] == pytest.approx(theirs["volume"]["coverage"], abs=0)
    assert ours["volume"]["unsafe_share"] == theirs["volume"]["unsafe_share"]
    assert 0.7 < ours["volume"]["coverage"] < 0.9


def test_incremental_builder_equals_batch(world):
    lengths = dict(seed_spacing=0.6, box_half_extent=1.8,
                   filters={"trajectory_distance": 3.0, "swept_radius": 0.15},
                   observed_free={"cell_size": 0.15, "max_range": 5.0},
                   vertical={"up": [0.0, 0.0, 1.0], "floor_height": 0.0, "ceiling_height": 2.5})
    b = navspace.IncrementalBuilder(**lengths)
    positions = world.trajectory.positions
    pts = world.points.points
    chunks = np.array_split(np.arange(len(pts)), 4)
    poses = np.array_split(np.arange(len(positions)), 4)
    added = []
    for pose_idx, point_idx in zip(poses, chunks):
        update = b.add(navspace.Trajectory(positions[pose_idx]), pts[point_idx])
        assert update.built and len(update.new_regions) > 0 and update.time_s > 0
        assert 0 <= update.replayed <= update.reused + len(update.changed_regions)
        assert not update.structure_changed  # up, floor and ceiling given: no tiles either
        added.append(pts[point_idx])
    batch = navspace.build_free_space(np.concatenate(added), positions, **lengths)
    assert_same_regions(b.map, batch)
    # A graph updated in place equals the graph built afresh.
    graph = navspace.RegionGraph(batch, robot_radius=0.05)
    index = navspace.RegionIndex(b.map, robot_radius=0.05)
    taken, computed = graph.update(b.map, index)
    assert taken == len(b.map.adjacency) and computed == 0  # nothing changed
    fresh = navspace.RegionGraph(b.map, index)
    np.testing.assert_array_equal(graph.edges, fresh.edges)
    np.testing.assert_array_equal(graph.edge_points, fresh.edge_points)
    # An index given the last one takes its regions over and answers as a fresh one.
    again = navspace.RegionIndex(b.map, robot_radius=0.05, previous=index)
    assert again.num_reused == index.num_usable > 0 and index.num_reused == 0
    lo, hi = index.bounds
    states = lo + (hi - lo) * np.random.default_rng(3).random((2000, 3))
    np.testing.assert_array_equal(again.find(states), index.find(states))
    other = navspace.RegionIndex(b.map, robot_radius=0.1, previous=index)
    assert other.num_reused == 0  # another radius: nothing to take over


def test_incremental_keyframes_with_defaults(world):
    """Defaults work: lengths fixed after the warm-up keyframes, observations passed through."""
    b = navspace.IncrementalBuilder(warmup_keyframes=5)
    obs = world.points.observations
    first = np.full(len(world.points), len(world.trajectory))
    np.minimum.at(first, obs[:, 1], obs[:, 0])
    order = np.argsort(first, kind="stable")  # points in order of first sight
    new_index = np.empty_like(order)
    new_index[order] = np.arange(len(order))
    pts = world.points.points
    t = world.trajectory
    for k in range(5):
        seen = new_index[obs[(obs[:, 0] == k) & (first[obs[:, 1]] < k), 1]]
        u = b.add_keyframe(navspace.Trajectory(t.positions[k:k + 1], t.quaternions[k:k + 1]),
                           pts[order[first[order] == k]], sorted(seen.tolist()))
        assert u.built == (k == 4)
    assert b.options.seed_spacing is not None and b.options.body_frame == "auto"
    assert b.map.report["body_frame"]["frame"] == "camera"
    # The rest in one chunk, observations renumbered to the builder's points.
    rest = obs[obs[:, 0] >= 5]
    mapped = np.stack([rest[:, 0], new_index[rest[:, 1]]], axis=1)
    later = order[first[order] >= 5]
    u = b.add(navspace.Trajectory(t.positions[5:], t.quaternions[5:]), pts[later], mapped)
    assert u.built and len(u.new_regions) > 50
    batch = navspace.build_free_space(
        navspace.MapPoints(b.points, np.concatenate(
            [np.stack([obs[obs[:, 0] < 5, 0], new_index[obs[obs[:, 0] < 5, 1]]], axis=1),
             mapped])),
        b.trajectory, b.options)
    assert_same_regions(b.map, batch)


def test_real_orbslam2_map(data_dir):
    folder = data_dir / "orbslam2_mono_keyframes_mappoints"
    pts = navspace.read_points(folder / "MapPointsInKeyFrames.txt")
    traj = navspace.read_trajectory(folder / "KeyFrameTrajectory.txt")
    assert len(pts.observations) > 0
    m = navspace.build_free_space(pts, traj)
    assert len(m) > 100 and all(r.certificate.certified for r in m.regions)
    p = traj.positions
    path = navspace.plan(m, p[0], p[len(p) // 2])
    assert path.solved, path.message
    idx = navspace.RegionIndex(m)
    mids = 0.5 * (path.waypoints[1:] + path.waypoints[:-1])
    assert idx.contains(mids).all()
    assert idx.segment_inside(path.waypoints[:-1], path.waypoints[1:]).all()
