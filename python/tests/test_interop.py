"""asperity's PLY maps opened by the programs users open them with (issue 19, interop).

Each test runs the real program when it is installed and skips otherwise; CI installs them
(.ci/run), all but ParaView (Debian's paraview + python3-paraview: 540 MB installed). The
expected values come from asperity's CSV of the same run (or the input positions, or the PLY's
bytes decoded here by hand), not from asperity's own PLY reader: what is checked is what the
other program decoded. What each program showed, and the CloudCompare GUI checked by hand:
docs/interop.md.
"""

import csv
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("ASPERITY_CLI", os.path.join(ROOT, "build", "bin", "asperity"))


def bumpy_grid(n=24, amplitude=0.05):
    """A height field z = a sin(3x) cos(2y) on an n x n grid: rough and smooth parts, no file."""
    xs = np.linspace(0.0, 1.0, n)
    V = np.array([(x, y, amplitude * np.sin(18 * x) * np.cos(4 * y) * (x > 0.5)) for y in xs
                  for x in xs])
    F = []
    for j in range(n - 1):
        for i in range(n - 1):
            a = j * n + i
            F += [(a, a + 1, a + n + 1), (a, a + n + 1, a + n)]
    return V, np.array(F)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The roughness map of the grid: PLY with every field, and the CSV of the same run."""
    d = tmp_path_factory.mktemp("interop")
    V, F = bumpy_grid()
    off = d / "grid.off"
    with open(off, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(V), len(F)))
        f.writelines("%.17g %.17g %.17g\n" % tuple(v) for v in V)
        f.writelines("3 %d %d %d\n" % tuple(t) for t in F)
    ply, table, vtk = d / "grid.ply", d / "grid.csv", d / "grid.vtk"
    subprocess.run([CLI, "roughness", str(off), "-o", str(ply), "--csv", str(table),
                    "--vtk", str(vtk), "--scale", "0.05", "--all-fields", "--quiet"], check=True)
    with open(table) as f:
        rows = list(csv.DictReader(f))
    fields = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "vertex"}
    assert np.ptp(fields["roughness"]) > 0  # a map worth checking: not one value
    return {"dir": d, "ply": ply, "vtk": vtk, "fields": fields, "n": len(V), "V": V,
            "faces": len(F)}


def decode_vertices(path):
    """The vertex records of a binary little-endian PLY, decoded from its header by hand."""
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    types = {"float": "<f4", "double": "<f8", "uint8": "u1", "uchar": "u1"}
    names, n, element = [], 0, None
    for line in data[:end].decode().splitlines():
        words = line.split()
        if words[:1] == ["element"]:
            element = words[1]
            if element == "vertex":
                n = int(words[2])
        elif words[:1] == ["property"] and element == "vertex":
            names.append((words[2], types[words[1]]))
    return np.frombuffer(data[end:], dtype=np.dtype(names), count=n)


def close_to_float(decoded, expected, atol=0.0):
    """The PLY holds float32 values; the CSV 9 significant digits of the same doubles."""
    return np.allclose(np.asarray(decoded, float), expected, rtol=2e-7, atol=atol)


@pytest.mark.skipif(shutil.which("CloudCompare") is None, reason="CloudCompare not installed")
def test_cloudcompare_command_line_loads_every_field(run, tmp_path):
    # CloudCompare's own command line: open, take the vertices, save them as text with a header.
    out = tmp_path / "vertices.asc"
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    r = subprocess.run(["CloudCompare", "-SILENT", "-AUTO_SAVE", "OFF", "-O", str(run["ply"]),
                        "-EXTRACT_VERTICES", "-C_EXPORT_FMT", "ASC", "-ADD_HEADER",
                        "-SAVE_CLOUDS", "FILE", str(out)],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    lines = out.read_text().splitlines()
    header = lines[0].lstrip("/").split()
    data = np.array([[float(x) for x in line.split()] for line in lines[1:]])
    assert data.shape[0] == run["n"]
    for name in ("roughness", "kmax", "kav", "kav_smoothed"):
        assert name in header, header  # CloudCompare names a scalar_NAME property NAME
        # The ASC file has 12 decimals: an absolute rounding of 5e-13 on top of float's.
        assert close_to_float(data[:, header.index(name)], run["fields"][name], 1e-12), name
    for c in "RGB":
        assert c in header
    colours = data[:, [header.index(c) for c in "RGB"]]
    assert colours.min() >= 0 and colours.max() <= 255 and np.ptp(colours) > 0


def test_meshio_reads_fields_and_unsigned_colours(run):
    meshio = pytest.importorskip("meshio")
    m = meshio.read(str(run["ply"]))
    assert len(m.points) == run["n"]
    data = m.point_data
    assert close_to_float(data["scalar_roughness"], run["fields"]["roughness"])
    assert close_to_float(data["quality"], run["fields"]["roughness"])
    for c in ("red", "green", "blue"):
        # 0..255 (meshio decodes the PLY type "uchar" as int8: asperity writes "uint8").
        assert data[c].dtype == np.uint8, (c, data[c].dtype)
    assert int(data["red"].max()) > 127  # viridis' yellow end: a value int8 would wrap


@pytest.mark.skipif(shutil.which("meshlabserver") is None or shutil.which("xvfb-run") is None,
                    reason="meshlabserver or xvfb-run not installed")
def test_meshlab_reads_quality_and_colours(run, tmp_path):
    # MeshLab reads its per-vertex scalar from "quality" and the colours; it writes them back
    # (float x y z, uchar r g b a, float quality), which is decoded here by hand.
    out = tmp_path / "meshlab.ply"
    r = subprocess.run(["xvfb-run", "-a", "meshlabserver", "-i", str(run["ply"]), "-o", str(out),
                        "-m", "vc", "vq"], capture_output=True, text=True, timeout=180)
    assert r.returncode == 0 and out.exists(), r.stdout + r.stderr
    data = out.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    assert "property float quality" in header and "property uchar red" in header, header
    record = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"),
                       ("b", "u1"), ("a", "u1"), ("q", "<f4")])
    assert header.index("property uchar red") < header.index("property float quality")
    rows = np.frombuffer(data[end:end + run["n"] * record.itemsize], dtype=record)
    assert close_to_float(rows["q"], run["fields"]["roughness"])
    assert np.ptp(rows["r"]) > 0


# ParaView's PLY reader seen from pvpython: the point-data arrays with their values, the points
# and the number of cells, as JSON on stdout (pvpython is ParaView's own interpreter).
PARAVIEW_DUMP = """
import json, sys
from paraview import servermanager
from paraview.simple import GetParaViewVersion, OpenDataFile
reader = OpenDataFile(sys.argv[1])
data = servermanager.Fetch(reader)
arrays = {}
for i in range(data.GetPointData().GetNumberOfArrays()):
    a = data.GetPointData().GetArray(i)
    k = a.GetNumberOfComponents()
    arrays[a.GetName()] = {"type": a.GetDataTypeAsString(), "values": [
        [a.GetComponent(j, c) for c in range(k)] for j in range(a.GetNumberOfTuples())]}
points = data.GetPoints()
print(json.dumps({"version": str(GetParaViewVersion()), "reader": reader.GetXMLName(),
                  "point_type": points.GetData().GetDataTypeAsString(),
                  "points": [points.GetPoint(j) for j in range(points.GetNumberOfPoints())],
                  "cells": data.GetNumberOfCells(), "arrays": arrays}))
"""


def paraview_open(path, tmp_path):
    script = tmp_path / "paraview_dump.py"
    script.write_text(PARAVIEW_DUMP)
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    r = subprocess.run(["pvpython", str(script), str(path)], env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


needs_paraview = pytest.mark.skipif(shutil.which("pvpython") is None,
                                    reason="ParaView (pvpython) not installed")


@needs_paraview
def test_paraview_reads_geometry_and_colours_of_the_ply(run, tmp_path):
    seen = paraview_open(run["ply"], tmp_path)
    assert seen["reader"] == "PLYReader"
    assert seen["cells"] == run["faces"]
    # VTK's PLY reader keeps points as float32 whatever the file holds (ours: double here).
    assert seen["point_type"] == "float"
    assert np.array_equal(np.array(seen["points"]), run["V"].astype(np.float32).astype(float))
    # The colours arrive as one 3-component unsigned char array "RGB", byte for byte.
    ours = decode_vertices(run["ply"])
    rgb = np.array(seen["arrays"]["RGB"]["values"])
    assert seen["arrays"]["RGB"]["type"] == "unsigned char"
    assert np.array_equal(rgb, np.stack([ours["red"], ours["green"], ours["blue"]], axis=1))
    # A field that ParaView shows must hold the CSV's values under either name.
    shown = {}
    for name, expected in run["fields"].items():
        for candidate in ("scalar_" + name, name):
            if candidate in seen["arrays"]:
                shown[name] = candidate
                values = np.array(seen["arrays"][candidate]["values"])[:, 0]
                assert close_to_float(values, expected), candidate
    if seen["version"].startswith("5.11"):
        # What README says of ParaView 5.11: its PLY reader keeps x y z, nx ny nz, u v and
        # red green blue (alpha) only, so no field and not "quality" either.
        assert shown == {} and "quality" not in seen["arrays"], seen["arrays"].keys()


@needs_paraview
def test_paraview_reads_every_field_after_meshio_convert(run, tmp_path):
    # The route README gives ParaView users: meshio rewrites the PLY as VTU, fields included.
    meshio = pytest.importorskip("meshio")
    vtu = tmp_path / "grid.vtu"
    meshio.write(str(vtu), meshio.read(str(run["ply"])))
    seen = paraview_open(vtu, tmp_path)
    assert seen["cells"] == run["faces"]
    assert np.array_equal(np.array(seen["points"]), run["V"])  # doubles kept
    for name, expected in run["fields"].items():
        array = seen["arrays"]["scalar_" + name]
        assert array["type"] == "float", name
        assert close_to_float(np.array(array["values"])[:, 0], expected), name
    assert close_to_float(np.array(seen["arrays"]["quality"]["values"])[:, 0],
                          run["fields"]["roughness"])
    ours = decode_vertices(run["ply"])
    for c in ("red", "green", "blue"):
        assert np.array_equal(np.array(seen["arrays"][c]["values"])[:, 0], ours[c]), c


def ply_colours(path):
    ours = decode_vertices(path)
    return np.stack([ours["red"], ours["green"], ours["blue"]], axis=1)


def ply_field_names(path):
    """The PLY's fields in file order (scalar_NAME properties), which the VTK output keeps."""
    return [n[len("scalar_"):] for n in decode_vertices(path).dtype.names
            if n.startswith("scalar_")]


@needs_paraview
def test_paraview_reads_every_field_of_the_vtk_output(run, tmp_path):
    # `roughness --vtk`: the output for ParaView, whose PLY reader drops the fields.
    seen = paraview_open(run["vtk"], tmp_path)
    assert seen["cells"] == run["faces"]
    assert seen["point_type"] == "double"
    assert np.array_equal(np.array(seen["points"]), run["V"])
    assert set(seen["arrays"]) == set(ply_field_names(run["ply"])) | {"RGB"}  # no "quality"
    for name, expected in run["fields"].items():
        assert seen["arrays"][name]["type"] == "float", name
        assert close_to_float(np.array(seen["arrays"][name]["values"])[:, 0], expected), name
    assert seen["arrays"]["RGB"]["type"] == "unsigned char"
    assert np.array_equal(np.array(seen["arrays"]["RGB"]["values"]), ply_colours(run["ply"]))


def test_meshio_reads_every_field_of_the_vtk_output(run):
    meshio = pytest.importorskip("meshio")
    m = meshio.read(str(run["vtk"]))
    assert np.array_equal(m.points, run["V"])
    assert sum(len(c.data) for c in m.cells if c.type == "triangle") == run["faces"]
    for name, expected in run["fields"].items():
        assert close_to_float(m.point_data[name].ravel(), expected), name


def test_python_write_vtk_gives_the_cli_bytes(run, tmp_path):
    # The same fields and colours through the Python door: the same file, byte for byte.
    import asperity
    V, F = asperity.read_mesh(str(run["dir"] / "grid.off"))
    ours = decode_vertices(run["ply"])
    fields = {name: ours["scalar_" + name].astype(float) for name in ply_field_names(run["ply"])}
    out = tmp_path / "py.vtk"
    asperity.write_vtk(str(out), V, F, fields=fields, colors=ply_colours(run["ply"]))
    assert out.read_bytes() == run["vtk"].read_bytes()
