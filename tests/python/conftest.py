"""Fixtures of the Python module's tests: the built-in world, maps built by the module and by the
command line tool, and the shared real data (../shared/data), skipped with a message where absent.

ctest sets PYTHONPATH (the build tree's package), NAVSPACE_CLI and NAVSPACE_DATA_DIR."""
import os
import pathlib
import subprocess

import pytest

import navspace


@pytest.fixture(scope="session")
def world():
    return navspace.make_world("square_loop")


@pytest.fixture(scope="session")
def built(world):
    return navspace.build_free_space(world.points, world.trajectory)


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("NAVSPACE_CLI")
    if not path or not pathlib.Path(path).is_file():
        pytest.skip("NAVSPACE_CLI is not set to the navspace command line tool (ctest sets it)")
    return path


def run_cli(cli, *args):
    result = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, f"navspace {' '.join(map(str, args))}: {result.stderr}"
    return result


@pytest.fixture(scope="session")
def cli_map_dir(cli, tmp_path_factory):
    """`navspace build` on the built-in world: the C++ results the module must reproduce."""
    out = tmp_path_factory.mktemp("cli_map")
    run_cli(cli, "build", "--out", out)
    return out


@pytest.fixture(scope="session")
def demo_files(cli, tmp_path_factory):
    """The built-in world as plain files (points.ply, trajectory_tum.txt), as users have them."""
    out = tmp_path_factory.mktemp("demo_data")
    run_cli(cli, "demo-data", "--out", out)
    return out


@pytest.fixture(scope="session")
def data_dir():
    path = pathlib.Path(os.environ.get("NAVSPACE_DATA_DIR", "../shared/data"))
    if not (path / "orbslam2_mono_keyframes_mappoints").is_dir():
        pytest.skip(f"the shared real data is not at {path} (outside this workplace)")
    return path
