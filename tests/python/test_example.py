"""The Python example runs on the built-in world as plain files and draws its picture."""
import os
import pathlib
import subprocess
import sys

import pytest


def test_plan_from_files_example(demo_files, tmp_path):
    pytest.importorskip("matplotlib")
    source = pathlib.Path(os.environ.get("NAVSPACE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
    out = tmp_path / "top.png"
    result = subprocess.run(
        [sys.executable, source / "examples/python/plan_from_files.py",
         demo_files / "points.ply", demo_files / "trajectory_tum.txt", "--out", out],
        capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert result.returncode == 0, result.stderr
    assert "path: solved" in result.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20000


def test_show_grid_example(cli, cli_map_dir, tmp_path):
    pytest.importorskip("matplotlib")
    from conftest import run_cli
    run_cli(cli, "export", "--map", cli_map_dir, "--format", "occupancy-grid", "--out", tmp_path)
    source = pathlib.Path(os.environ.get("NAVSPACE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
    out = tmp_path / "grid.png"
    result = subprocess.run(
        [sys.executable, source / "examples/python/show_grid.py", tmp_path / "map.yaml",
         "--map", cli_map_dir, "--out", out],
        capture_output=True, text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:4] == b"\x89PNG"
