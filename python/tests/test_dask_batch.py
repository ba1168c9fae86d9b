"""asperity.dask_batch runs the library's batch step on Dask workers: its outputs are
`asperity batch`'s byte for byte (timings aside) for every input format and option, a re-run
after any change recomputes, and a cluster it cannot use is said in one line."""

import json
import os
import re
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import asperity
from test_asperity import CLI, bumpy_sphere, icosphere

pytest.importorskip("dask.distributed")

ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))


def float_ply(path, V, F):
    """A binary little-endian PLY with float32 positions, written here (not by asperity)."""
    header = (f"ply\nformat binary_little_endian 1.0\nelement vertex {len(V)}\n"
              "property float x\nproperty float y\nproperty float z\n"
              f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n")
    faces = np.zeros(len(F), dtype=[("n", "u1"), ("v", "<i4", (3,))])
    faces["n"], faces["v"] = 3, F
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.asarray(V, dtype="<f4").tobytes())
        f.write(faces.tobytes())


def inputs_of_every_format(folder):
    """Text OFF and OBJ, float PLY, double PLY, binary STL, and a broken file."""
    folder.mkdir()
    paths = []
    for k, (ext, (V, F)) in enumerate([(".off", bumpy_sphere(3, seed=1)),
                                       (".obj", bumpy_sphere(3, seed=2)),
                                       ("_float.ply", bumpy_sphere(3, seed=3)),
                                       ("_double.ply", bumpy_sphere(3, seed=4)),
                                       (".stl", icosphere(3, radius=3.0))]):
        path = folder / f"mesh{k}{ext}"
        if ext == "_float.ply":
            float_ply(path, V, F)
        else:
            asperity.write_mesh(str(path), V, F)
        paths.append(str(path))
    assert b"property double x" in open(paths[3], "rb").read(300)
    broken = folder / "broken.off"
    broken.write_text("OFF\n3 1 0\n0 0 0\n")
    return paths + [str(broken)]


# What a run measures rather than computes (docs/run-record.md).
MEASURED = {"timings_s", "seconds", "threads", "peak_rss_bytes"}


def unmeasured(record):
    if isinstance(record, dict):
        return {k: unmeasured(v) for k, v in record.items() if k not in MEASURED}
    return record


def comparable(path):
    """A file's bytes; JSON without its measurements; summaries without their seconds."""
    text = path.read_bytes()
    if path.suffix == ".json":
        return unmeasured(json.loads(text))
    if path.name == "summary.jsonl":
        return [unmeasured(json.loads(line)) for line in text.decode().splitlines()]
    if path.name == "summary.csv":  # the seconds column is the one before the error
        rows = []
        for line in text.decode().splitlines():
            head, seconds, error = line.rsplit(",", 2) if line.count(",") >= 2 else (line, "", "")
            rows.append((head, error))
        return rows
    return text


def every_file(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def dask_batch(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "asperity.dask_batch", *map(str, args)],
                          capture_output=True, text=True, env=ENV, timeout=timeout)


@pytest.mark.parametrize("options", [
    [],
    ["--smoothing", "feature", "--iterations", "3", "--fix-boundary", "--curvature-radius",
     "0.03", "--threads", "2"],
    # Options that dask_batch has from the field table only (no line of its own).
    ["--lambda", "0.5", "--mu", "-0.55", "--radius-rule", "auto", "--path", "proxy",
     "--proxy-edge", "0.5", "--proxy-min-reduction", "1"],
])
def test_dask_batch_equals_cli_batch_byte_for_byte(tmp_path, options):
    if not os.path.exists(CLI):
        pytest.skip(f"no CLI at {CLI}")
    meshes = inputs_of_every_format(tmp_path / "in")
    cli_dir, dask_dir = tmp_path / "cli", tmp_path / "dask"
    scales = "0.04,0.08"
    cli = subprocess.run([CLI, "batch", *meshes, "-o", str(cli_dir), "--scale", scales,
                          "--quiet", *options], capture_output=True, text=True)
    assert cli.returncode == 2, cli.stderr  # one mesh failed
    run = dask_batch(*meshes, "-o", dask_dir, "--scale", scales, "--workers", "2", "--quiet",
                     *options)
    assert run.returncode == 2, run.stderr
    files = every_file(cli_dir)
    assert len(files) == 5 * 3 + 2  # PLY, JSON and record per mesh; two summaries
    assert every_file(dask_dir) == files
    for name in files:
        assert comparable(dask_dir / name) == comparable(cli_dir / name), name
    record = json.loads((cli_dir / "mesh2_float.json").read_text())
    assert record["parameters"]["smoothing"]["variant"] == (
        "feature" if "--smoothing" in options else "robust")
    # A second run finds every finished mesh and skips it; a changed input is computed again.
    V, F = icosphere(2)
    asperity.write_mesh(meshes[0], V, F)
    again = dask_batch(*meshes[:5], "-o", dask_dir, "--scale", scales, "--workers", "2",
                       "--quiet", *options)
    assert again.returncode == 0, again.stderr
    statuses = [line.split(",")[2] for line in
                (dask_dir / "summary.csv").read_text().splitlines()[1:]]
    assert statuses == ["ok"] + ["skipped"] * 4


def changed_options(valid):
    """{name: another value} for every option of asperity.roughness_option_fields() (the
    field table of the library, not a list typed here) but scale and auto_scale, which a batch
    takes as its scales: a bool flipped, an int one up, a float times 0.8 (or 1.25), a choice
    the next one; `valid(name, value)` says whether the library takes it."""
    out = {}
    for f in asperity.roughness_option_fields():
        name, default = f["name"], f["default"]
        if name in ("scale", "auto_scale"):
            continue
        if f["type"] == "bool":
            candidates = [not default]
        elif f["type"] == "int":
            candidates = [default + 1, default - 1]
        elif f["type"] == "float":
            candidates = [default * 0.8, default * 1.25]
        else:
            i = f["choices"].index(default)
            candidates = [f["choices"][(i + 1) % len(f["choices"])]]
        out[name] = next(v for v in candidates if valid(name, v))
    return out


def test_every_option_and_the_input_change_the_batch_step(tmp_path):
    """batch_mesh, the step dask_batch runs: each option changed in turn is computed again,
    the same call again is skipped."""
    path = tmp_path / "m.off"
    asperity.write_mesh(str(path), *bumpy_sphere(3))
    out = str(tmp_path / "out")

    def step(scales=(0.05,), **options):
        return asperity.batch_mesh(str(path), "m", out, scales=list(scales),
                                   options=options)["status"]

    def valid(name, value):
        try:
            asperity.batch_mesh(str(path), "m", str(tmp_path / "probe"), options={name: value})
            return True
        except ValueError:
            return False

    changes = changed_options(valid)
    assert len(changes) == len(asperity.roughness_option_fields()) - 2
    assert step() == "ok" and step() == "skipped"
    for name, value in changes.items():
        assert step(**{name: value}) == "ok", name
        assert step(**{name: value}) == "skipped", name
        assert step() == "ok", name
    for scales in ([0.06], [0.05, 0.06], [0.06, 0.05]):
        assert step(scales) == "ok", scales
    assert step() == "ok"
    assert asperity.batch_mesh(str(path), "m", out, scales=[0.05], threads=2)["status"] == \
        "skipped"  # threads change no output
    path.write_text(path.read_text().replace("OFF", "OFF\n# same mesh, other bytes", 1))
    assert step() == "ok"
    with pytest.raises(ValueError, match="no option 'smoothing.lamda'"):
        step(**{"smoothing.lamda": 0.5})


def test_dask_reruns_after_each_option_and_input_change(tmp_path):
    """dask_batch itself against one scheduler: every option by --option NAME=VALUE, then the
    input's content, each recomputes; the unchanged run skips."""
    from asperity import dask_batch
    from dask.distributed import LocalCluster

    path = tmp_path / "m.off"
    asperity.write_mesh(str(path), *bumpy_sphere(3))
    out = tmp_path / "out"

    def valid(name, value):
        try:
            asperity.batch_mesh(str(path), "m", str(tmp_path / "probe"), options={name: value})
            return True
        except ValueError:
            return False

    def text(value):
        return str(value).lower() if isinstance(value, bool) else repr(value) \
            if isinstance(value, float) else str(value)

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        def status(*options):
            argv = [str(path), "-o", str(out), "--scale", "0.05", "--quiet",
                    "--scheduler", cluster.scheduler_address]
            for name, value in options:
                argv += ["--option", f"{name}={text(value)}"]
            assert dask_batch.main(argv) == 0
            return (out / "summary.csv").read_text().splitlines()[1].split(",")[2]

        assert status() == "ok" and status() == "skipped"
        for name, value in changed_options(valid).items():
            assert status((name, value)) == "ok", name
            assert status() == "ok", name
        assert status() == "skipped"
        path.write_text(path.read_text().replace("OFF", "OFF\n# other bytes", 1))
        assert status() == "ok"
        assert status() == "skipped"


def dying_once(path, name, *rest):
    """dask_batch's task, except that the worker computing mesh1 dies the first time (the
    process exits, as a worker killed by the OOM killer does)."""
    from asperity import dask_batch
    marker = path + ".died"
    if name == "mesh1" and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(1)
    return dask_batch.process(path, name, *rest)


def test_a_lost_worker_is_reported_and_its_mesh_run_again(tmp_path, capsys):
    if not os.path.exists(CLI):
        pytest.skip(f"no CLI at {CLI}")
    from asperity import dask_batch
    meshes = inputs_of_every_format(tmp_path / "in")[:5]
    assert dask_batch.main([*meshes, "-o", str(tmp_path / "dask"), "--workers", "2", "--quiet"],
                           task=dying_once) == 0
    err = capsys.readouterr().err
    assert os.path.exists(meshes[1] + ".died")
    # The worker's tasks: mesh1, and any other the scheduler had queued on it.
    lost = re.search(r"worker \S+ was lost while it computed (.*); Dask ran them again", err)
    assert lost and "mesh1" in lost.group(1).split(", "), err
    cli = subprocess.run([CLI, "batch", *meshes, "-o", str(tmp_path / "cli"), "--quiet",
                          "--threads", "1"], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    files = every_file(tmp_path / "cli")
    assert every_file(tmp_path / "dask") == files
    for name in files:
        assert comparable(tmp_path / "dask" / name) == comparable(tmp_path / "cli" / name), name


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def one_line_error(run):
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1, run.stderr
    return lines[0]


def test_an_unreachable_scheduler_is_one_line(tmp_path):
    mesh = tmp_path / "m.off"
    asperity.write_mesh(str(mesh), *icosphere(2))
    run = dask_batch(mesh, "-o", tmp_path / "out", "--scheduler",
                     f"tcp://127.0.0.1:{free_port()}", "--timeout", "2")
    assert "cannot reach the scheduler" in one_line_error(run)


@pytest.mark.parametrize("address", ["foo://host:1", "tcp://127.0.0.1:port", "tcp://:::1"])
def test_a_malformed_scheduler_address_is_one_line(tmp_path, address):
    mesh = tmp_path / "m.off"
    asperity.write_mesh(str(mesh), *icosphere(2))
    run = dask_batch(mesh, "-o", tmp_path / "out", "--scheduler", address, "--timeout", "2")
    line = one_line_error(run)
    assert address in line and "scheduler" in line, line


def test_no_worker_and_a_worker_without_asperity_are_one_line(tmp_path):
    mesh = tmp_path / "m.off"
    asperity.write_mesh(str(mesh), *icosphere(2))
    address = f"tcp://127.0.0.1:{free_port()}"
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", address.rsplit(":", 1)[1], "--dashboard-address", ":0"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=ENV)
    worker = None
    try:
        time.sleep(3)
        run = dask_batch(mesh, "-o", tmp_path / "out", "--scheduler", address, "--timeout", "3")
        assert "no Dask worker joined" in one_line_error(run)
        # A worker whose interpreter cannot import asperity (no PYTHONPATH to the module).
        bare = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        if subprocess.run([sys.executable, "-c", "import asperity"], env=bare,
                          capture_output=True, cwd=tmp_path).returncode == 0:
            pytest.skip("asperity is importable without PYTHONPATH here")
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
             "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=bare,
            cwd=tmp_path)
        run = dask_batch(mesh, "-o", tmp_path / "out", "--scheduler", address, "--timeout", "30")
        line = one_line_error(run)
        assert "cannot import asperity" in line and "PYTHONPATH=" in line, line
    finally:
        for p in (worker, scheduler):
            if p is not None:
                p.terminate()
                p.wait(timeout=30)
