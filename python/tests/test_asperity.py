"""Tests of the asperity Python module (run by `make test` with Debian's python3).

The CLI (ASPERITY_CLI, default build/bin/asperity) and the module run the same library: the
module's maps must equal the CLI's outputs byte for byte.
"""

import json
import os
import subprocess
import tarfile
import threading
import time

import numpy as np
import pytest

import asperity

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("ASPERITY_CLI", os.path.join(ROOT, "build", "bin", "asperity"))
CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"


def icosphere(subdivisions=3, radius=1.0):
    """A geodesic sphere made here (no file): the icosahedron, each face split in four."""
    t = (1 + 5**0.5) / 2
    V = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    F = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    V = [np.array(v, float) / np.linalg.norm(v) for v in V]
    for _ in range(subdivisions):
        mid = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                m = V[a] + V[b]
                V.append(m / np.linalg.norm(m))
                mid[key] = len(V) - 1
            return mid[key]

        G = []
        for a, b, c in F:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            G += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        F = G
    return radius * np.array(V), np.array(F, dtype=np.int32)


def bumpy_sphere(subdivisions=4, amplitude=0.02, seed=1):
    V, F = icosphere(subdivisions)
    rng = np.random.default_rng(seed)
    V = V * (1 + amplitude * rng.uniform(-1, 1, size=(len(V), 1)) * (V[:, 1:2] > 0))
    return V, F


@pytest.fixture(scope="module")
def dragon(tmp_path_factory):
    """CGAL's ChineseDragon-10kv.off from Debian's libcgal-demo (installed by install-deps)."""
    if not os.path.exists(CGAL_DATA):
        pytest.skip("libcgal-demo not installed")
    path = tmp_path_factory.mktemp("mesh") / "dragon.off"
    with tarfile.open(CGAL_DATA) as archive:
        data = archive.extractfile("data/meshes/ChineseDragon-10kv.off").read()
    path.write_bytes(data)
    return str(path)


def cli(*args):
    if not os.path.exists(CLI):
        pytest.skip(f"no CLI at {CLI}")
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, check=True)


def test_maps_equal_the_cli_byte_for_byte(dragon, tmp_path):
    out = tmp_path / "cli.ply"
    cli("roughness", dragon, "-o", out, "--all-fields", "--scale", 0.02, "--quiet")
    V, F = asperity.read_mesh(dragon)
    r = asperity.roughness(V, F, scale=0.02)
    mine = tmp_path / "py.ply"
    fields = {"roughness": r.roughness, "quality": r.roughness, "kmax": r.kmax, "kav": r.kav,
              "kmax_smoothed": r.kmax_smoothed, "kav_smoothed": r.kav_smoothed}
    asperity.write_ply(str(mine), V, F, fields=fields, colors=asperity.colorize(r.roughness),
                       units={n: "1/L" for n in fields}, scales={n: 0.02 for n in fields})
    assert mine.read_bytes() == out.read_bytes()
    with pytest.raises(ValueError, match="positive finite"):
        asperity.write_ply(str(mine), V, F, fields=fields, scales={"kav": float("nan")})
    with pytest.raises(ValueError, match="not a field"):
        asperity.write_ply(str(mine), V, F, fields=fields, units={"kmin": "1/L"})
    # The PLY's float properties read back as the module's values rounded to float.
    _, _, stored = asperity.read_fields(str(out))
    assert np.array_equal(stored["roughness"], r.roughness.astype(np.float32).astype(np.float64))
    # Beside parity, properties that do not come from either side: R is the asymmetric
    # difference of the two window means (eqs. 6-7), exactly in the module and to float
    # rounding in the CLI's file ...
    assert np.array_equal(r.roughness, np.maximum(0.0, r.kav - r.kav_smoothed))
    assert (r.kav < r.kav_smoothed).any() and (r.roughness > 0).any()
    bound = 2.0**-23 * (np.abs(stored["kav"]) + np.abs(stored["kav_smoothed"])) * 2
    assert np.all(np.abs(stored["roughness"] - np.maximum(0, stored["kav"] - stored["kav_smoothed"]))
                  <= bound)
    # ... and k_max of a sphere is 1/r: 2 in units of L = 2r (the ball, eps/2 = 0.06 L, spans
    # four edge lengths; the tensor is within 5 % there, docs/algorithms.md).
    Vs, Fs = icosphere(5)
    L = (Vs.max(0) - Vs.min(0)).max()
    k = asperity.roughness(Vs, Fs, scale=0.12).kmax
    assert abs(k.mean() / L - 1) < 0.05 and abs(k / L - 1).max() < 0.075


def test_compress_matches_the_cli_and_round_trips(dragon, tmp_path):
    out = tmp_path / "cli.asp"
    cli("compress", dragon, "-o", out, "--mode", "two-level", "--quiet")
    V, F = asperity.read_mesh(dragon)
    blob = asperity.compress(V, F, mode="two-level")
    assert blob == out.read_bytes()
    V2, F2 = asperity.decompress(blob)
    assert F2.shape == F.shape
    # Every coordinate within half the coarsest step (rough class at L / 2^9) of an input one.
    L = (V.max(0) - V.min(0)).max()
    assert np.abs(np.sort(V2, axis=0) - np.sort(V, axis=0)).max() <= L / 2**9 / 2 * 1.0001


def test_compress_target_matches_the_cli_and_meets_the_bound(tmp_path):
    V, F = bumpy_sphere(3)
    src = tmp_path / "in.ply"
    asperity.write_mesh(str(src), V, F)
    blob = asperity.compress(V, F, target={"max-error": 1e-3})
    V2, F2 = asperity.decompress(blob)
    # Every decoded vertex within 1e-3 L of an input vertex (the bound the search promises).
    L = (V.max(0) - V.min(0)).max()
    d = np.sqrt(((V2[:, None, :] - V[None, :, :]) ** 2).sum(-1)).min(1)
    assert d.max() <= 1e-3 * L
    assert len(asperity.compress(V, F, target={"max-error": 1e-2})) <= len(blob)
    with pytest.raises(ValueError, match="unreachable: the best reached is max-error="):
        asperity.compress(V, F, target={"max-error": 1e-9})
    for bad in ({"psnr": 40}, {"msdm2": 2}, {"msdm2": 0.1, "rms": 0.1}, "msdm2=0.1"):
        with pytest.raises(ValueError):
            asperity.compress(V, F, target=bad)
    if os.path.exists(CLI):
        out = tmp_path / "cli.asp"
        cli("compress", src, "-o", out, "--target", "max-error=1e-3", "--quiet")
        assert out.read_bytes() == blob


def test_batch_equals_the_cli_and_resumes(tmp_path):
    V, F = icosphere(3)
    a, b = tmp_path / "a.off", tmp_path / "b.ply"
    asperity.write_mesh(str(a), V, F)
    asperity.write_mesh(str(b), *bumpy_sphere(3))
    broken = tmp_path / "broken.off"
    broken.write_text("OFF\n3 1 0\n0 0 0\n")
    inputs = [str(a), str(broken), str(b)]
    out = tmp_path / "py"
    first = asperity.batch(inputs, str(out), scales=[0.05, 0.1], jobs=2)
    assert [m["status"] for m in first] == ["ok", "failed", "ok"]
    assert first[1]["error"] and [len(m["scales"]) for m in first] == [2, 0, 2]
    again = asperity.batch(inputs, str(out), scales=[0.05, 0.1])
    assert [m["status"] for m in again] == ["skipped", "failed", "skipped"]
    assert again[2]["scales"][1]["max"] == pytest.approx(first[2]["scales"][1]["max"], rel=1e-8)
    if not os.path.exists(CLI):
        pytest.skip(f"no CLI at {CLI}")
    subprocess.run([CLI, "batch", *inputs, "-o", str(tmp_path / "cli"), "--scale", "0.05,0.1",
                    "--quiet"], capture_output=True, check=False)
    for name in ("a.ply", "b.ply"):
        assert (out / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()

    def rows(path):  # without the seconds and error columns
        return [r.rsplit(",", 2)[0] for r in (path / "summary.csv").read_text().splitlines()]

    first_rows = rows(tmp_path / "cli")
    asperity.batch(inputs, str(tmp_path / "py2"), scales=[0.05, 0.1])
    assert rows(tmp_path / "py2") == first_rows


def test_analytic_values_and_defaults():
    V, F = icosphere(5, radius=2.0)
    c = asperity.curvature(V, F, radius_absolute=0.3)
    assert c.radius == 0.3
    # A sphere of radius 2: both principal curvatures 1/2, within the few per cent that the
    # triangulation costs at this ball radius (tests/curvature_test.cpp has the C++ bound).
    assert np.allclose(c.kmax, 0.5, rtol=0.03) and np.allclose(c.kmin, 0.5, rtol=0.03)
    r = asperity.roughness(V, F)
    assert r.roughness.shape == (len(V),) and r.roughness.dtype == np.float64
    assert r.curvature_radius == pytest.approx(0.01 / 2)  # default scale 0.01, rho = eps/2
    assert asperity.compare(V, F, V, F, metric="msdm2").value == 0.0
    assert float(asperity.compare(V, F, V, F, metric="rms")) == 0.0


def test_rough_region_is_rougher():
    V, F = bumpy_sphere()
    r = asperity.roughness(V, F, scale=0.03).roughness
    top = V[:, 1] > 0.2
    bottom = V[:, 1] < -0.2
    assert r[top].mean() > 10 * max(r[bottom].mean(), 1e-12)
    for method in ["gl", "m1", "m2", "curvature-variance", "fmpd"]:
        values = asperity.estimate(V, F, method)
        assert values.shape == (len(V),)


def test_the_path_that_ran_and_its_stages():
    # 2,562 vertices against a proxy of about 360 at eps = 0.25: fine enough for the proxy.
    V, F = icosphere(4)
    exact = asperity.roughness(V, F, scale=0.25)
    proxy = asperity.roughness(V, F, scale=0.25, path="proxy")
    assert exact.path == "exact" and "proxy_transfer" not in exact.timings
    assert proxy.path == "proxy"
    assert proxy.timings["proxy_build"] > 0 and proxy.timings["proxy_transfer"] > 0


def test_dtype_shape_and_order_are_converted_or_refused():
    V, F = bumpy_sphere(3)
    reference = asperity.roughness(V, F).roughness
    fortran = np.asfortranarray(V)
    assert np.array_equal(asperity.roughness(fortran, F).roughness, reference)
    assert np.array_equal(asperity.roughness(V, F.astype(np.int64)).roughness, reference)
    assert np.array_equal(asperity.roughness(V, F.astype(np.uint32)).roughness, reference)
    strided = np.zeros((len(V), 6))
    strided[:, ::2] = V
    assert np.array_equal(asperity.roughness(strided[:, ::2], F).roughness, reference)
    with pytest.raises(ValueError, match="integers"):
        asperity.roughness(V, F.astype(np.float64))
    with pytest.raises(ValueError, match="shape"):
        asperity.roughness(V[:, :2], F)
    with pytest.raises(ValueError, match="real numbers"):
        asperity.roughness(V.astype(str), F)
    bad = F.copy()
    bad[0, 0] = -1
    with pytest.raises(ValueError, match="out of range"):
        asperity.roughness(V, bad)
    big = F.copy()
    big[0, 0] = len(V)
    with pytest.raises(ValueError):
        asperity.roughness(V, big)


def test_errors_are_python_exceptions(tmp_path):
    V, F = icosphere(2)
    with pytest.raises(ValueError, match="scale"):
        asperity.roughness(V, F, scale=2)
    with pytest.raises(ValueError, match="radius_rule"):
        asperity.roughness(V, F, radius_rule="nope")
    nan = V.copy()
    nan[3, 1] = np.nan
    with pytest.raises(ValueError):
        asperity.roughness(nan, F)
    with pytest.raises(OSError):
        asperity.read_mesh(str(tmp_path / "missing.off"))
    broken = tmp_path / "broken.off"
    broken.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(ValueError, match="broken.off"):
        asperity.read_mesh(str(broken))
    with pytest.raises(ValueError):
        asperity.decompress(b"not a stream")
    with pytest.raises(ValueError, match="metric"):
        asperity.compare(V, F, V, F, metric="psnr")
    assert issubclass(asperity.InvalidInput, ValueError)
    assert issubclass(asperity.IoError, OSError)


def test_computation_releases_the_gil():
    V, F = icosphere(6)  # 41K vertices: a few tenths of a second
    start = time.perf_counter()
    asperity.roughness(V, F, scale=0.03, threads=1)
    alone = time.perf_counter() - start
    done = threading.Event()
    stamps = []

    def work():
        asperity.roughness(V, F, scale=0.03, threads=1)
        done.set()

    worker = threading.Thread(target=work)
    start = time.perf_counter()
    worker.start()
    while not done.is_set():
        stamps.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    # With the GIL held through the computation this loop could not run while it lasts: one
    # gap between its ticks would be as long as the computation. Released, the ticks go on.
    gaps = np.diff([start] + stamps)
    assert alone > 0.1
    assert len(stamps) > 10
    assert gaps.max() < 0.5 * alone, (gaps.max(), alone)


def png_pixels(path):
    """Decodes an 8-bit RGB or RGBA PNG (the five row filters): (width, height, H x W x 3)."""
    import struct
    import zlib
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    at, idat, header = 8, b"", None
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    width, height, depth, colour = header[:4]
    assert depth == 8 and colour in (2, 6), header
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, previous = [], np.zeros(stride, np.int64)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int64)
        if kind == 1:  # sub: a running sum along the row, per channel
            line = np.cumsum(line.reshape(-1, bpp), axis=0).reshape(-1) & 255
        elif kind == 2:  # up
            line = (line + previous) & 255
        elif kind in (3, 4):  # average, Paeth: sequential along the row
            out, up = line.tolist(), previous.tolist()
            for i in range(stride):
                a = out[i - bpp] if i >= bpp else 0
                b, c = up[i], up[i - bpp] if i >= bpp else 0
                if kind == 3:
                    out[i] = (out[i] + (a + b) // 2) & 255
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    out[i] = (out[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
            line = np.array(out, np.int64)
        rows.append(line.astype(np.uint8).tobytes())
        previous = line
    pixels = np.frombuffer(b"".join(rows), np.uint8).reshape(height, width, bpp)[:, :, :3]
    return width, height, pixels


def test_render_writes_a_png(tmp_path):
    V, F = bumpy_sphere(3)
    r = asperity.roughness(V, F, scale=0.03)
    path = tmp_path / "map.png"
    asperity.render(str(path), V, F, r.roughness, views=["front", "top"], width=320, height=200)
    width, height, pixels = png_pixels(path)
    assert (width, height) == (320, 200)
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50  # a picture, not a fill
    again = tmp_path / "again.png"
    asperity.render(str(again), V, F, r.roughness, views=["front", "top"], width=320, height=200)
    assert again.read_bytes() == path.read_bytes()
    # The colours follow the values: the field y (up in the front view) in viridis, whose
    # green share G / (R + G + B) grows from 0.01 (low) to 0.44 (high) and does not depend on
    # the diffuse light; the field -y turns the picture upside down. The left half of the
    # picture is in the view (the colour bar is on the right).
    for sign in (1, -1):
        path = tmp_path / f"y{sign}.png"
        asperity.render(str(path), V, F, sign * V[:, 1], width=320, height=200)
        _, _, p = png_pixels(path)
        p = p[:, :160].astype(float)
        # The coloured pixels: not the white background, not grey text or outlines.
        surface = np.argwhere(p.max(axis=2) - p.min(axis=2) > 30)
        top, bottom = surface[:, 0].min(), surface[:, 0].max()
        share = p[:, :, 1] / np.maximum(p.sum(axis=2), 1)
        upper = np.mean([share[y, x] for y, x in surface if y < top + (bottom - top) / 4])
        lower = np.mean([share[y, x] for y, x in surface if y > bottom - (bottom - top) / 4])
        # viridis over the top quarter of the values: shares 0.44 to 0.51; the bottom: 0.01-0.29
        assert sign * (upper - lower) > 0.15, (sign, upper, lower)


def test_render_has_the_clis_caption_and_unit(tmp_path):
    # `asperity render MESH` captions the picture "NAME: roughness, eps = E L" and labels the
    # colour bar "roughness (1/L)"; Python's render of the same map must be the same picture.
    V, F = bumpy_sphere(3)
    mesh = tmp_path / "bumpy.off"
    asperity.write_mesh(str(mesh), V, F)
    V, F = asperity.read_mesh(str(mesh))
    cli = tmp_path / "cli.png"
    subprocess.run([CLI, "render", str(mesh), "-o", str(cli), "--scale", "0.03", "--size",
                    "320x200", "--quiet"], check=True)
    r = asperity.roughness(V, F, scale=0.03)
    size = {"width": 320, "height": 200}
    typed = tmp_path / "typed.png"  # the caption typed out: the unit is the default's
    asperity.render(str(typed), V, F, r.roughness, title="bumpy.off: roughness, \u03b5 = 0.03 L",
                    **size)
    assert typed.read_bytes() == cli.read_bytes()
    # The caption made from the map: its eps from the result (or scale=), its name from name=.
    for values, extra in ((r, {}), (r.roughness, {"scale": 0.03})):
        py = tmp_path / "py.png"
        asperity.render(str(py), V, F, values, name="bumpy.off", **extra, **size)
        assert py.read_bytes() == cli.read_bytes(), extra
    # Without a name or eps the caption is the field alone, as the CLI's for a map without one.
    bare, plain = tmp_path / "bare.png", tmp_path / "plain.png"
    asperity.render(str(bare), V, F, r.roughness, **size)
    asperity.render(str(plain), V, F, r.roughness, title="roughness", unit="1/L", **size)
    assert bare.read_bytes() == plain.read_bytes()
    # Another field of the result is drawn with its own values, in 1/L.
    kmax, typed_kmax = tmp_path / "kmax.png", tmp_path / "typed_kmax.png"
    asperity.render(str(kmax), V, F, r, field="kmax", **size)
    asperity.render(str(typed_kmax), V, F, r.kmax, field="kmax", unit="1/L",
                    title="kmax, \u03b5 = 0.03 L", **size)
    assert kmax.read_bytes() == typed_kmax.read_bytes()
    with pytest.raises(ValueError, match="field"):
        asperity.render(str(kmax), V, F, r, field="nope", **size)


def test_scale_auto_is_the_clis(dragon, tmp_path):
    out = tmp_path / "cli.json"
    cli("roughness", dragon, "-o", tmp_path / "cli.ply", "--csv", tmp_path / "cli.csv",
        "--json", out, "--scale", "auto", "--quiet")
    V, F = asperity.read_mesh(dragon)
    r = asperity.roughness(V, F, scale="auto")
    assert r.scale_auto and not asperity.roughness(V, F, scale=0.02).scale_auto
    assert r.scale == json.loads(out.read_text())["maps"]["roughness"]["scale"]
    cli_r = np.loadtxt(tmp_path / "cli.csv", delimiter=",", skiprows=1, usecols=1)
    assert np.allclose(cli_r, r.roughness, rtol=1e-8, atol=1e-12)
    with pytest.raises(ValueError, match="scale"):
        asperity.roughness(V, F, scale="coarse")


def test_a_list_of_scales_gives_each_single_map(dragon):
    V, F = asperity.read_mesh(dragon)
    maps = asperity.roughness(V, F, scale=[0.01, 0.02])
    assert isinstance(maps, list) and [m.scale for m in maps] == [0.01, 0.02]
    for m in maps:
        one = asperity.roughness(V, F, scale=m.scale)
        assert np.array_equal(m.roughness, one.roughness)
        assert np.array_equal(m.kav_smoothed, one.kav_smoothed)
    assert not np.array_equal(maps[0].roughness, maps[1].roughness)
    with pytest.raises(ValueError, match="scale"):
        asperity.roughness(V, F, scale=[0.01, "x"])
    with pytest.raises(ValueError, match="scale"):
        asperity.roughness(V, F, scale=[])


def test_a_curvature_radius_alone_means_fixed_as_in_the_cli(tmp_path):
    V, F = bumpy_sphere(3)
    r = asperity.roughness(V, F, scale=0.05, curvature_radius=0.05)
    assert r.curvature_radius == 0.05  # fixed: rho is the radius given, not eps/2
    assert asperity.roughness(V, F, scale=0.05).curvature_radius == 0.025  # rho = eps/2
    with pytest.raises(ValueError, match="does not apply"):
        asperity.roughness(V, F, radius_rule="scale", curvature_radius=0.05)
    mesh, out = tmp_path / "m.off", tmp_path / "cli.ply"
    asperity.write_mesh(str(mesh), V, F)
    cli("roughness", mesh, "-o", out, "--scale", 0.05, "--curvature-radius", 0.05, "--quiet")
    mine = tmp_path / "py.ply"
    asperity.write_ply(str(mine), V, F, fields={"roughness": r.roughness, "quality": r.roughness},
                       colors=asperity.colorize(r.roughness),
                       units={"roughness": "1/L", "quality": "1/L"},
                       scales={"roughness": 0.05, "quality": 0.05})
    assert mine.read_bytes() == out.read_bytes()


def bowtie():
    """Two triangles sharing one vertex only: a non-manifold vertex."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0.1], [0, -1, 0.2]], float)
    F = np.array([[0, 1, 2], [0, 3, 4]], np.int32)
    return V, F


@pytest.mark.parametrize("metric", ["hausdorff", "rms", "msdm", "msdm2"])
def test_compare_refuses_a_non_manifold_mesh_as_the_cli(tmp_path, metric):
    V, F = bowtie()
    with pytest.raises(ValueError, match="non-manifold"):
        asperity.compare(V, F, V, F, metric=metric)
    path = tmp_path / "bowtie.off"
    asperity.write_mesh(str(path), V, F)
    if not os.path.exists(CLI):
        pytest.skip(f"no CLI at {CLI}")
    run = subprocess.run([CLI, "compare", str(path), str(path), "--metric", metric],
                         capture_output=True, text=True)
    assert run.returncode == 2 and "non-manifold" in run.stderr, run.stderr


def test_results_describe_themselves_and_defaults_list_every_keyword():
    V, F = icosphere(2)
    r = asperity.roughness(V, F, scale=0.05)
    text = repr(r)
    assert text.startswith("<asperity.Roughness %d vertices, eps 0.05 L" % len(V)), text
    assert "exact" in text and len(text) < 200
    c = asperity.curvature(V, F)
    assert repr(c).startswith("<asperity.Curvature %d vertices" % len(V))
    # A distance of 1e-9 L is not "0.000000": the value in the repr keeps its digits.
    d = asperity.compare(V, F, V * (1 + 2e-9), F, metric="hausdorff", samples=2)
    assert d.value > 0 and float(repr(d).strip("<>").split()[2]) == pytest.approx(d.value, rel=1e-5), repr(d)
    # Every keyword of roughness() (pybind11 puts the signature on the docstring's first line).
    doc = asperity.roughness.__doc__.splitlines()[0]
    keywords = [k.split(":")[0].strip() for k in doc[doc.index("(") + 1:doc.index(")")].split(",")]
    d = asperity.roughness_defaults
    keywords = [k for k in keywords if not k.startswith("**")]  # the table's other fields
    for k in keywords:
        if k in ("V", "F"):
            continue
        assert k in d, (k, sorted(d))
    # curvature_radius applies to the rules 'fixed' and 'auto' only (the library refuses it
    # beside 'scale'): the default map is the one of every other default given explicitly.
    explicit = asperity.roughness(
        V, F, **{k: d[k] for k in keywords if k not in ("V", "F", "curvature_radius")})
    assert np.array_equal(explicit.roughness, asperity.roughness(V, F).roughness)
