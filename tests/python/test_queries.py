"""Vectorised queries equal the scalar ones and an independent NumPy evaluation; the planner
answers as `navspace plan` does; long calls release the GIL."""
import json
import threading
import time

import numpy as np
import pytest

import navspace
from conftest import run_cli

RADIUS = 0.05


@pytest.fixture(scope="module")
def index(built):
    return navspace.RegionIndex(built, robot_radius=RADIUS)


@pytest.fixture(scope="module")
def states(index):
    rng = np.random.default_rng(7)
    lo, hi = index.bounds
    x = rng.uniform(lo, hi, size=(3000, 3))
    x[:5] = np.nan  # a non-finite state is in no region
    x[5] = [np.inf, 0, 0]
    return x


def test_contains_equals_numpy_and_scalar(built, index, states):
    inside = index.contains(states)
    assert inside.shape == (len(states),) and inside.dtype == np.bool_
    # Independently: some region with A x <= b - r (the erosion by a ball, rows unit length).
    expected = np.zeros(len(states), dtype=bool)
    finite = np.isfinite(states).all(axis=1)
    for r in built.regions:
        expected |= np.all(np.nan_to_num(states) @ r.A.T <= r.b - RADIUS, axis=1) & finite
    assert 0.05 < expected.mean() < 0.95
    np.testing.assert_array_equal(inside, expected)
    for i in range(0, len(states), 97):
        assert index.contains(states[i]) == inside[i]
    assert not index.contains(states[:6]).any()


def test_other_queries_vectorised_equal_scalar(index, states):
    find = index.find(states)
    clearance = index.clearance(states)
    regions, distances = index.nearest(states[:300])
    assert find.dtype == np.int32 and clearance.dtype == np.float64
    np.testing.assert_array_equal(find >= 0, index.contains(states))
    assert np.all(clearance[find >= 0] >= 0) and np.all(clearance[find < 0] <= 0)
    assert np.isneginf(clearance[:5]).all()
    for i in range(0, 300, 13):
        assert index.find(states[i]) == find[i]
        assert index.clearance(states[i]) == clearance[i]
        assert index.nearest(states[i]) == (regions[i], distances[i])
    ok = regions >= 0
    np.testing.assert_array_equal(distances[ok & (find[:300] >= 0)], 0.0)
    assert np.all(distances[ok & (find[:300] < 0)] > 0)


def test_segments_vectorised_equal_scalar(built, index):
    seeds = np.array([r.seed for r in built.regions])
    p, q = seeds[:-1], seeds[1:]
    inside = index.segment_inside(p, q)
    cover = index.cover(p, q)
    assert inside.mean() > 0.9  # consecutive seeds: the segment is kept inside by construction
    np.testing.assert_array_equal(inside, cover >= 1.0)
    for i in range(0, len(p), 7):
        assert index.segment_inside(p[i], q[i]) == inside[i]
        assert index.cover(p[i], q[i]) == cover[i]
    with pytest.raises(navspace.InputError, match="same N"):
        index.segment_inside(p, q[:-1])


def test_plan_equals_cli(built, cli, cli_map_dir, tmp_path):
    run_cli(cli, "plan", "--map", cli_map_dir, "--out", tmp_path, "--robot-radius", RADIUS)
    theirs = json.loads((tmp_path / "path.json").read_text())
    path = navspace.plan(built, theirs["start"], theirs["goal"], robot_radius=RADIUS)
    assert path.solved and path.status == "solved" and bool(path)
    np.testing.assert_array_equal(path.waypoints, np.array(theirs["waypoints"]))
    graph = navspace.RegionGraph(built, robot_radius=RADIUS)
    again = graph.plan(theirs["start"], theirs["goal"])
    np.testing.assert_array_equal(again.waypoints, path.waypoints)
    assert graph.num_edges == len(graph.edges) > 0
    e = graph.edges
    assert np.all(e[:, 0] < e[:, 1]) and len(graph.components) == graph.num_nodes
    # Every edge point lies in both eroded regions.
    for (a, b), x in zip(e[::25], graph.edge_points[::25]):
        for region in (a, b):
            A, bb = graph.index.eroded(int(region))
            assert np.all(A @ x <= bb + 1e-9)


def test_plan_outside_is_a_status(built):
    path = navspace.plan(built, [1e3, 1e3, 1e3], built.regions[0].seed)
    assert path.status == "start_outside" and not path.solved
    assert path.nearest_region >= 0 and path.nearest_distance > 100
    with pytest.raises(navspace.InputError):
        navspace.plan(built, [np.nan, 0, 0], built.regions[0].seed)


def test_long_calls_release_the_gil(world):
    ticks = 0
    done = threading.Event()

    def build():
        navspace.build_free_space(world.points, world.trajectory, num_threads=1)
        done.set()

    thread = threading.Thread(target=build)
    start = time.perf_counter()
    thread.start()
    while not done.is_set():
        ticks += 1
    thread.join()
    elapsed = time.perf_counter() - start
    # With the GIL held through the build this loop would run only at the two ends of it.
    assert elapsed > 0.02 and ticks > 10000, (ticks, elapsed)


def test_occupancy_grid_equals_cli(built, cli, cli_map_dir, tmp_path):
    grid = navspace.occupancy_grid(built, robot_radius=RADIUS)
    run_cli(cli, "export", "--map", cli_map_dir, "--format", "occupancy-grid", "--robot-radius",
            RADIUS, "--out", tmp_path / "cli")
    theirs = json.loads((tmp_path / "cli" / "map.json").read_text())
    assert grid.cells.shape == (theirs["height"], theirs["width"])
    assert grid.free_cells == theirs["free_cells"] > 1000
    assert grid.resolution == theirs["resolution"] and list(grid.origin) == theirs["origin"]
    (tmp_path / "py").mkdir()
    assert grid.write(tmp_path / "py") == ["map.pgm", "map.yaml", "map.json"]
    assert (tmp_path / "py" / "map.pgm").read_bytes() == (tmp_path / "cli" / "map.pgm").read_bytes()
    # Free cells: their centres at the band's heights lie in the index eroded by the radius.
    index = navspace.RegionIndex(built, robot_radius=RADIUS)
    rows, cols = np.nonzero(grid.cells == 0)
    for r, c in list(zip(rows, cols))[::50]:
        for h in grid.band:
            assert index.contains(grid.cell_centre(int(c), int(r), h))
    graph = navspace.RegionGraph(built, robot_radius=RADIUS)
    g = navspace.region_graph_json(built, graph)
    assert len(g["edges"]) == graph.num_edges and len(g["nodes"]) == len(built)
    assert navspace.regions_obj(built).count("\no region_") == len(built)
