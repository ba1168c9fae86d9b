"""Issue 19, done when: every option of the roughness family, enumerated from the library's
field table (asperity.roughness_fields, the table the CLI's options and --help come from),
gives the same result through the CLI and through Python: the same map (the CLI's CSV, 9
significant digits, against the module's doubles printed the same way) or the same refusal.
`asperity batch` with the same option writes the same PLY bytes as `asperity roughness`."""

import csv
import json
import os
import subprocess

import numpy as np
import pytest

import asperity
from test_asperity import CLI, bumpy_sphere

pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="no asperity CLI")


def candidates(field):
    """Values other than the default, in range, derived from the table's entry."""
    d = field["default"]
    if field["type"] == "flag":
        return [not d]
    if field["type"] == "choice":
        return [c for c in field["choices"].split(", ") if c != d]
    if field["type"] == "integer":
        return [v for v in (d + 1, d - 1) if field["lo"] <= v <= field["hi"]]
    out = []
    for v in (d * 1.1, d * 0.9, (field["lo"] + field["hi"]) / 2):
        above = v > field["lo"] if field["open_lo"] else v >= field["lo"]
        below = v < field["hi"] if field["open_hi"] else v <= field["hi"]
        if above and below and v != d:
            out.append(v)
    return out


def cli_text(field, value):
    if field["type"] == "flag":
        return []
    return [repr(float(value)) if field["type"] == "real" else str(value)]


def run_cli(args):
    return subprocess.run([CLI] + args, capture_output=True, text=True)


def python_map(V, F, kwargs):
    try:
        return asperity.roughness(V, F, **kwargs), None
    except ValueError as e:
        return None, str(e)


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    V, F = bumpy_sphere(3)
    path = tmp_path_factory.mktemp("fields") / "m.off"
    asperity.write_mesh(str(path), V, F)
    return V, F, str(path)


def test_every_roughness_option_same_through_cli_and_python(mesh, tmp_path):
    V, F, path = mesh
    compared = 0
    for field in asperity.roughness_fields:
        if not field["option"]:
            continue  # the library's and Python's only (no CLI spelling)
        for value in candidates(field):
            kwargs = {field["name"]: value}
            extra = []
            if field["name"].startswith("proxy_"):  # applies only to the proxy path
                kwargs["path"] = "proxy"
                extra = ["--path", "proxy"]
            if field["type"] == "flag" and not value:
                continue  # a flag can only be switched on from the command line
            csv_path = tmp_path / "m.csv"
            r = run_cli(["roughness", path, "-o", str(tmp_path / "m.ply"), "--csv", str(csv_path),
                         "--quiet", field["option"]] + cli_text(field, value) + extra)
            result, error = python_map(V, F, kwargs)
            assert (r.returncode == 0) == (result is not None), (field["name"], value, r.stderr,
                                                                 error)
            if result is None:
                continue
            with open(csv_path) as f:
                rows = list(csv.DictReader(f))
            for column, values in (("roughness", result.roughness), ("kmax", result.kmax),
                                   ("kav", result.kav), ("kav_smoothed", result.kav_smoothed)):
                assert [row[column] for row in rows] == ["%.9g" % x for x in values], (
                    field["name"], value, column)
            compared += 1
    # Every field with a CLI spelling compared at least once (a refusal proves nothing).
    assert compared >= sum(1 for f in asperity.roughness_fields if f["option"]), compared


def test_batch_takes_every_option_as_roughness(mesh, tmp_path):
    _, _, path = mesh
    for field in asperity.roughness_fields:
        if not field["option"] or field["name"] == "scale":
            continue
        value = candidates(field)[0]
        args = [field["option"]] + cli_text(field, value)
        if field["name"].startswith("proxy_"):
            args += ["--path", "proxy"]
        one = run_cli(["roughness", path, "-o", str(tmp_path / "one.ply"), "--quiet"] + args)
        out = tmp_path / ("batch_" + field["name"])
        many = run_cli(["batch", path, "-o", str(out), "--quiet"] + args)
        assert (one.returncode == 0) == (many.returncode == 0), (field["name"], one.stderr,
                                                                  many.stderr)
        if one.returncode == 0:
            assert (out / "m.ply").read_bytes() == (tmp_path / "one.ply").read_bytes(), field


def test_defaults_are_the_table():
    d = asperity.roughness_defaults
    for field in asperity.roughness_fields:
        assert d[field["name"]] == field["default"]
    # curvature_radius alone means 'fixed' in Python as on the command line.
    V, F = bumpy_sphere(2)
    alone = asperity.roughness(V, F, curvature_radius=0.05)
    assert alone.curvature_radius == 0.05
    fixed = asperity.roughness(V, F, radius_rule="fixed", curvature_radius=0.05)
    assert np.array_equal(alone.roughness, fixed.roughness)


# What a run measures rather than computes (docs/run-record.md).
MEASURED = {"timings_s", "seconds", "threads", "peak_rss_bytes"}


def unmeasured(record):
    if isinstance(record, dict):
        return {k: unmeasured(v) for k, v in record.items() if k not in MEASURED}
    return record


def test_batch_every_option_same_through_cli_and_python(mesh, tmp_path):
    """`asperity batch` and asperity.batch, each option of the table in turn (a value other
    than the default, from the table), each door into its own folder: the same refusals, the
    same PLY bytes and run record (measurements aside), and every change is computed again
    ('ok'), never taken for the previous run's ('skipped')."""
    _, _, path = mesh
    cli_dir, py_dir = tmp_path / "cli", tmp_path / "py"
    scale = ["--scale", "0.05"]

    def both(args, kwargs, what):
        cli = run_cli(["batch", path, "-o", str(cli_dir), "--quiet"] + scale + args)
        try:
            py = asperity.batch([path], str(py_dir), scales=[0.05], **kwargs)
        except ValueError as e:
            assert cli.returncode == 2 and "must" in cli.stderr, (what, cli.stderr, e)
            return False
        assert cli.returncode == 0, (what, cli.stderr)
        assert py[0]["status"] == "ok", (what, py[0])
        status = (cli_dir / "summary.csv").read_text().splitlines()[1].split(",")[2]
        assert status == "ok", what
        assert (cli_dir / "m.ply").read_bytes() == (py_dir / "m.ply").read_bytes(), what
        records = [unmeasured(json.loads((d / "m.json").read_text())) for d in (cli_dir, py_dir)]
        assert records[0] == records[1], what
        return True

    assert both([], {}, "defaults")
    tried = 0
    for field in asperity.roughness_fields:
        if not field["option"] or field["name"] == "scale":
            continue
        accepted = False
        for value in candidates(field):
            args, kwargs = [field["option"]] + cli_text(field, value), {field["name"]: value}
            if field["name"].startswith("proxy_"):  # applies only to the proxy path
                args, kwargs = args + ["--path", "proxy"], dict(kwargs, path="proxy")
            if both(args, kwargs, (field["name"], value)):
                accepted = True
                break
        assert accepted, field["name"]
        tried += 1
    assert tried == sum(1 for f in asperity.roughness_fields
                        if f["option"] and f["name"] != "scale")


def test_every_function_takes_the_keywords_of_its_table(tmp_path):
    """The keywords of curvature, compare, compress, render, roughness and batch are their
    field tables (asperity.option_fields): each is listed in the docstring with its default,
    passing its default explicitly changes nothing, a value beyond its range is a ValueError
    and a name outside the table a TypeError."""
    V, F = bumpy_sphere(2)
    mesh_file = tmp_path / "m.off"
    asperity.write_mesh(str(mesh_file), V, F)
    values = np.linspace(0, 1, len(V))

    def png(name, **k):
        path = tmp_path / f"{name}.png"
        asperity.render(str(path), V, F, values, **k)
        return path.read_bytes()

    def one_batch(**k):
        out = asperity.batch([str(mesh_file)], str(tmp_path / "b"), scales=[0.1], **k)
        return (tmp_path / "b" / "m.ply").read_bytes(), out[0]["status"]

    calls = {
        "curvature": lambda **k: asperity.curvature(V, F, **k).kmax.tolist(),
        "compare": lambda **k: float(asperity.compare(V, F, V * 1.001, F, **k)),
        "compress": lambda **k: asperity.compress(V, F, **k),
        "render": lambda **k: png("r", **{"width": 128, "height": 128, "supersample": 1, **k}),
        "roughness": lambda **k: asperity.roughness(V, F, scale=0.1, **k).roughness.tolist(),
        "batch": lambda **k: one_batch(**k)[0],
    }
    assert set(calls) <= set(asperity.option_fields)
    for function, call in calls.items():
        doc = getattr(asperity, function).__doc__
        base = call()
        for field in asperity.option_fields[function]:
            name = field["name"]
            assert f"\n{name}: " in doc, (function, name)
            assert field["help"] in " ".join(doc.split()), (function, name)
            # The call gives render's size; a curvature radius alone means 'fixed' and a proxy
            # option needs path 'proxy' (the library's rules, tested above).
            if not (function == "render" and name in ("width", "height", "supersample")
                    or name == "curvature_radius" or name.startswith("proxy_")):
                assert call(**{name: field["default"]}) == base, (function, name)
            if field["type"] in ("real", "integer"):
                with pytest.raises(ValueError, match=name):
                    beyond = field["hi"] + (field["hi"] - field["lo"]) + 1
                    call(**{name: int(beyond) if field["type"] == "integer" else beyond})
            elif field["type"] == "choice":
                with pytest.raises(ValueError, match="must be one of"):
                    call(**{name: "no-such-" + name})
        with pytest.raises(TypeError, match="unexpected keyword argument 'no_such_option'"):
            call(no_such_option=1)


def test_compress_every_option_same_through_cli_and_python(mesh, tmp_path):
    """Each option of the codec's table (asperity.option_fields['compress']), every value
    other than the default that the table offers: `asperity compress` and asperity.compress
    write the same stream or both refuse."""
    _, _, path = mesh
    V, F = asperity.read_mesh(path)  # the mesh the CLI reads
    compared = 0
    for field in asperity.option_fields["compress"]:
        for value in candidates(field):
            out = tmp_path / "m.asp"
            cli = run_cli(["compress", path, "-o", str(out), "--quiet", field["option"]]
                          + cli_text(field, value))
            try:
                blob = asperity.compress(V, F, **{field["name"]: value})
            except ValueError as e:
                assert cli.returncode != 0, (field["name"], value, e)
                continue
            assert cli.returncode == 0, (field["name"], value, cli.stderr)
            assert out.read_bytes() == blob, (field["name"], value)
            compared += 1
    assert compared >= len(asperity.option_fields["compress"]), compared
    # bits below the default rough_bits alone: both doors lower rough_bits to bits (the
    # table's rule), neither refuses.
    out = tmp_path / "low.asp"
    cli = run_cli(["compress", path, "-o", str(out), "--quiet", "--mode", "two-level",
                   "--bits", "8"])
    assert cli.returncode == 0, cli.stderr
    assert out.read_bytes() == asperity.compress(V, F, mode="two-level", bits=8)


def test_render_every_roughness_option_same_through_cli_and_python(mesh, tmp_path):
    """`asperity render` of a mesh computes its map with the roughness options; Python computes
    the map (roughness) and draws it (render): each option of the table in turn, the same PNG
    bytes or the same refusal."""
    _, _, path = mesh
    V, F = asperity.read_mesh(path)
    picture = ["--size", "128x128", "--title", "T", "--quiet", "--scale", "0.05"]
    tried = 0
    for field in asperity.roughness_fields:
        if not field["option"] or field["name"] == "scale":
            continue
        accepted = False
        for value in candidates(field):
            args, kwargs = [field["option"]] + cli_text(field, value), {field["name"]: value}
            if field["name"].startswith("proxy_"):
                args, kwargs = args + ["--path", "proxy"], dict(kwargs, path="proxy")
            cli = run_cli(["render", path, "-o", str(tmp_path / "c.png")] + picture + args)
            result, error = python_map(V, F, dict(kwargs, scale=0.05))
            assert (cli.returncode == 0) == (result is not None), (field["name"], value,
                                                                   cli.stderr, error)
            if result is None:
                continue
            asperity.render(str(tmp_path / "p.png"), V, F, result.roughness, title="T",
                            width=128, height=128)
            assert (tmp_path / "c.png").read_bytes() == (tmp_path / "p.png").read_bytes(), (
                field["name"], value)
            accepted = True
            break
        assert accepted, field["name"]
        tried += 1
    assert tried == sum(1 for f in asperity.roughness_fields
                        if f["option"] and f["name"] != "scale")
