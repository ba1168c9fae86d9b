"""asperity.dask_batch on a LocalCluster of 2 workers gives the outputs of `asperity batch`."""

import os
import subprocess
import sys

import numpy as np
import pytest

import asperity
from test_asperity import CLI, bumpy_sphere, icosphere

pytest.importorskip("dask.distributed")


def columns(path, keep):
    with open(path) as f:
        return [",".join(line.rstrip("\n").split(",")[:keep]) for line in f]


def test_dask_batch_equals_cli_batch(tmp_path):
    if not os.path.exists(CLI):
        pytest.skip(f"no CLI at {CLI}")
    meshes = []
    for k, (V, F) in enumerate([bumpy_sphere(3, seed=1), bumpy_sphere(4, seed=2),
                                icosphere(3, radius=3.0)]):
        path = tmp_path / f"mesh{k}.off"
        asperity.write_mesh(str(path), V, F)
        meshes.append(str(path))
    broken = tmp_path / "broken.off"
    broken.write_text("OFF\n3 1 0\n0 0 0\n")
    meshes.append(str(broken))
    cli_dir, dask_dir = tmp_path / "cli", tmp_path / "dask"
    scales = "0.02,0.04"
    cli = subprocess.run([CLI, "batch", *meshes, "-o", str(cli_dir), "--scale", scales,
                          "--quiet"], capture_output=True, text=True)
    assert cli.returncode == 2  # one mesh failed
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    run = subprocess.run([sys.executable, "-m", "asperity.dask_batch", *meshes, "-o",
                          str(dask_dir), "--scale", scales, "--workers", "2", "--quiet"],
                         capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 2, run.stderr
    for k in range(3):
        assert (dask_dir / f"mesh{k}.ply").read_bytes() == (cli_dir / f"mesh{k}.ply").read_bytes()
    # Same summary, timings aside: mesh, input, status, counts and three statistics per scale.
    assert columns(dask_dir / "summary.csv", 11) == columns(cli_dir / "summary.csv", 11)
    assert "broken.off" in (dask_dir / "summary.csv").read_text()
    # A second run finds every finished mesh and skips it.
    again = subprocess.run([sys.executable, "-m", "asperity.dask_batch", *meshes[:3], "-o",
                            str(dask_dir), "--scale", scales, "--workers", "2", "--quiet"],
                           capture_output=True, text=True, env=env, timeout=300)
    assert again.returncode == 0, again.stderr
    statuses = [line.split(",")[2] for line in columns(dask_dir / "summary.csv", 3)[1:]]
    assert statuses == ["skipped"] * 3
