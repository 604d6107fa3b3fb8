"""Bad input raises the module's exceptions with the C++ library's messages, and loses nothing."""
import numpy as np
import pytest

import navspace


def test_exception_types():
    assert issubclass(navspace.InputError, ValueError)
    assert issubclass(navspace.OptionError, ValueError)
    assert issubclass(navspace.OutputError, OSError)
    assert issubclass(navspace.InputFileError, navspace.InputError)
    assert issubclass(navspace.InputFileError, OSError)


def test_missing_file(tmp_path):
    with pytest.raises(OSError) as e:
        navspace.read_points(tmp_path / "missing.ply")
    assert isinstance(e.value, navspace.InputFileError)
    assert "missing.ply: cannot open file" in str(e.value) and e.value.file.endswith("missing.ply")
    with pytest.raises(navspace.InputFileError):
        navspace.read_trajectory(tmp_path / "missing.txt", format="tum")
    with pytest.raises(navspace.InputFileError, match="no_map: no such map folder"):
        navspace.load_map(tmp_path / "no_map")


def test_wrong_columns_and_nan(tmp_path):
    f = tmp_path / "two.xyz"
    f.write_text("1 2 3\n4 5\n")
    with pytest.raises(navspace.InputError) as e:
        navspace.read_points(f, format="xyz")
    assert e.value.line == 2 and "two.xyz:2:" in str(e.value)
    t = tmp_path / "nan.tum"
    t.write_text("0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n")
    with pytest.raises(navspace.InputError, match="nan.tum:2"):
        navspace.read_trajectory(t, format="tum")
    with pytest.raises(navspace.OptionError, match="one of auto, ply"):
        navspace.read_points(f, format="obj")


def test_bad_arrays(world):
    traj = world.trajectory
    with pytest.raises(navspace.InputError, match=r"\(N, 3\).*\(10, 2\)"):
        navspace.build_free_space(np.zeros((10, 2)), traj)
    with pytest.raises(navspace.InputError, match="array of numbers"):
        navspace.build_free_space("points.ply", traj)
    with pytest.raises(navspace.InputError):
        navspace.build_free_space(np.zeros((0, 3)), traj)
    pts = world.points.points.copy()
    pts[3, 1] = np.nan
    with pytest.raises(navspace.InputError, match="non-finite|NaN|finite"):
        navspace.build_free_space(pts, traj)
    with pytest.raises(navspace.InputError, match="quaternions"):
        navspace.Trajectory(np.zeros((3, 3)), np.zeros((3, 4)))
    with pytest.raises(navspace.InputError, match="timestamps"):
        navspace.Trajectory(np.zeros((3, 3)), None, np.zeros(2))
    # The input arrays are left as they were.
    assert np.isnan(pts[3, 1]) and np.isfinite(np.delete(pts, 3, axis=0)).all()


def test_one_pose_trajectory_builds_one_seed(world):
    m = navspace.build_free_space(world.points.points, world.trajectory.positions[100:101],
                                  unknown="free", seed_spacing=0.5, box_half_extent=1.5,
                                  filters={"trajectory_distance": 3.0, "swept_radius": 0.1})
    assert len(m) == 1 and m.regions[0].contains(world.trajectory.positions[100])


def test_absurd_options(world):
    with pytest.raises(navspace.OptionError) as e:
        navspace.build_free_space(world.points, world.trajectory, k_nearest=0)
    assert e.value.field == "k_nearest"
    with pytest.raises(navspace.OptionError, match="unknown"):
        navspace.build_free_space(world.points, world.trajectory, unknown="maybe")
    with pytest.raises(navspace.OptionError) as e:
        navspace.build_free_space(world.points, world.trajectory, seed_spacing=1e-300)
    assert "seed_spacing" in str(e.value)
    with pytest.raises(TypeError, match="unknown option 'filters.radius'"):
        navspace.build_free_space(world.points, world.trajectory, filters={"radius": 1})
    with pytest.raises(TypeError, match="unknown option 'nope.x'"):
        navspace.build_options(**{"nope.x": 1})
    with pytest.raises(navspace.OptionError) as e:
        navspace.build_options(inflation={"max_iterations": "many"})
    assert e.value.field == "inflation.max_iterations"
    with pytest.raises(navspace.OptionError):
        navspace.RegionIndex(navspace.build_free_space(world.points, world.trajectory,
                                                       unknown="free"), robot_radius=-1.0)


def test_unwritable_folder(built, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(navspace.OutputError) as e:
        navspace.save_map(built, blocker / "map")
    assert "file" in e.value.path
    assert blocker.read_text() == "x"


def test_non_finite_queries_answer_not_free(built):
    idx = navspace.RegionIndex(built)
    assert idx.contains([np.nan, 0, 0]) is False
    assert idx.find([np.inf, 0, 0]) == -1
    with pytest.raises(navspace.InputError, match=r"\(3,\) or an \(N, 3\)"):
        idx.contains(np.zeros((4, 2)))
