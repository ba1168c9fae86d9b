"""Hostile arguments through every public function of the module (issue 21).

Each function is called with each of its arguments replaced by values the library refuses:
integers out of range or beyond a C int, huge and tiny floats, NaN and infinities, and wrong
types. Every call must raise ValueError or TypeError with a short message; none may crash or
exit the interpreter, so the calls run in a child interpreter and a crash fails the test with
the case that caused it.
"""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import asperity

# Run by the child: prints one JSON line per case, {"case", "outcome", "message"}, flushed before
# the next call so that the last line names a call that crashed.
CHILD = textwrap.dedent(
    r'''
    import json, math, sys
    import numpy as np
    import asperity

    out_dir = sys.argv[1]

    def octahedron():
        V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
        F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                      [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
        return V, F

    V, F = octahedron()
    n = len(V)
    mesh_file = out_dir + "/o.off"
    asperity.write_mesh(mesh_file, V, F)
    blob = asperity.compress(V, F)

    BIG = [10**400, 2**63, 2**31]
    THREADS = [-1, 1025, 100000, 2**31 - 1] + BIG + [1.5, "2", None, True]
    NUMBER_TYPES = ["0.1", None, [0.1], b"x", True]
    FRACTION = [1e-300, 5e-7, 1e300, -0.01, math.nan, math.inf, -math.inf, 10**400]
    TEXT = [1, None, b"x", "nope"]
    # None is these two's default ("not given": resolve_radius_rule), not a hostile value.
    RULE_TEXT = [t for t in TEXT if t is not None]
    RADIUS_TYPES = [t for t in NUMBER_TYPES if t is not None]

    def mesh_args(f):
        return {"V": [[[0, 0], [1, 0, 0]], "x", None, np.zeros((n, 2)), V.astype(str)],
                "F": [F.astype(float), [[0, 1]], None, "x", F + 100, -F]}

    cases = {
        "roughness": (lambda **k: asperity.roughness(**{"V": V, "F": F, **k}), {
            "scale": FRACTION + ["nope", [1e-300], [0.01, "x"], [], None, b"x"],
            "radius_rule": RULE_TEXT,
            "curvature_radius": FRACTION + RADIUS_TYPES,
            "smoothing": TEXT,
            "iterations": [-1, 1001] + BIG + [1.5, "5", None],
            "fix_boundary": ["yes", 2, None],
            "path": TEXT,
            "threads": THREADS,
            **mesh_args("roughness")}),
        "estimate": (lambda **k: asperity.estimate(**{"V": V, "F": F, "method": "gl", **k}), {
            "method": TEXT, "threads": THREADS, **mesh_args("estimate")}),
        "curvature": (lambda **k: asperity.curvature(**{"V": V, "F": F, **k}), {
            "radius": FRACTION + NUMBER_TYPES,
            "radius_absolute": [-1, math.nan, math.inf, 10**400, "x", None],
            "rule": TEXT, "threads": THREADS, **mesh_args("curvature")}),
        "compare": (lambda **k: asperity.compare(**{"V": V, "F": F, "V2": V, "F2": F, **k}), {
            "metric": TEXT,
            "scales": [0, 11] + BIG + [1.5, None],
            "direction": TEXT,
            "samples": [-1, 1001, 1e300, math.nan, math.inf, 10**400, "x", None],
            "threads": THREADS, **mesh_args("compare")}),
        "compress": (lambda **k: asperity.compress(**{"V": V, "F": F, "mode": "two-level", **k}), {
            "mode": TEXT,
            "bits": [3, 21] + BIG + [1.5, None],
            "rough_bits": [1, 12] + BIG + [None],
            "scale": FRACTION + NUMBER_TYPES,
            "predictor": TEXT,
            "beta": [-1, 101, math.nan, math.inf, 10**400, None],
            "masking_exponent": [0, 1e-300, 5, math.nan, math.inf, 10**400, None],
            "threads": THREADS, **mesh_args("compress")}),
        "batch": (lambda **k: asperity.batch(**{"inputs": [mesh_file],
                                                 "output_dir": out_dir + "/b", **k}), {
            "inputs": [mesh_file, [1], None, []],
            "output_dir": [1, None, ""],
            "scales": [[], [1e-300], [1e300], [math.nan], [0.01, 0.01], 0.01, ["x"], [10**400]],
            "radius_rule": RULE_TEXT,
            "curvature_radius": FRACTION + RADIUS_TYPES,
            "smoothing": TEXT,
            "iterations": [-1, 1001] + BIG + [None],
            "fix_boundary": ["yes", None],
            "jobs": [0, 257, 100000] + BIG + [None],
            "threads": THREADS}),
        "render": (lambda **k: asperity.render(**{"path": out_dir + "/r.png", "V": V, "F": F,
                                                  "values": np.arange(n, dtype=float),
                                                  "width": 200, "height": 200, **k}), {
            "path": [out_dir + "/r.jpg", 1, None],
            "values": [np.zeros(n - 1), "x", None, [[1, 2]]],
            "field": [1, None],
            "views": [["all", "front"], ["nope"], [], 1, None, "front,all"],
            "width": [0, 63, 127, 8193, 100000] + BIG + [1.5, None],
            "height": [0, 127, 8193] + BIG + [None],
            "colormap": TEXT,
            "range": [(0, 1, 2), (1, 0), (0, math.nan), (0, math.inf), "x", (0, 10**400), 5],
            "title": [1],
            "scale": ["x", 0, -0.01, math.nan, math.inf, 10**400],
            "unit": [1],
            "name": [1, None],
            **mesh_args("render")}),
        "colorize": (lambda **k: asperity.colorize(**{"values": np.arange(4.0), **k}), {
            "values": ["x", None, [[1, 2], [3]], np.zeros((2, 2))],
            "colormap": TEXT}),
        "write_ply": (lambda **k: asperity.write_ply(**{"path": out_dir + "/w.ply", "V": V,
                                                        "F": F, **k}), {
            "path": [1, None],
            "fields": [{1: np.zeros(n)}, {"a": "x"}, {"a": np.zeros(n - 1)}, [1], {"a b": np.zeros(n)}],
            "colors": [[[300.7, -1, 0]] * n, [[-1, 0, 0]] * n, [[256, 0, 0]] * n,
                       [[0.5, 0, 0]] * n, np.zeros((n, 2)), "x", [[math.nan, 0, 0]] * n],
            **mesh_args("write_ply")}),
        "write_ply units": (lambda **k: asperity.write_ply(**{
            "path": out_dir + "/w.ply", "V": V, "F": F, "fields": {"a": np.zeros(n)}, **k}), {
            "units": [{1: "u"}, {"nofield": "u"}, [1], {"a": 1}]}),
        "write_mesh": (lambda **k: asperity.write_mesh(**{"path": out_dir + "/w.off", "V": V,
                                                          "F": F, **k}), {
            "path": [1, None, out_dir + "/w.xyz"], **mesh_args("write_mesh")}),
        "read_mesh": (lambda **k: asperity.read_mesh(**k), {"path": [1, None, b"x"]}),
        "read_fields": (lambda **k: asperity.read_fields(**k), {"path": [1, None, b"x"]}),
        "decompress": (lambda **k: asperity.decompress(**k), {
            "blob": ["x", 1, None, b"", blob[:-3], b"garbage" * 10]}),
    }
    for name, (call, params) in cases.items():
        for param, values in params.items():
            for value in values:
                case = f"{name}({param}={value!r:.60})"
                print(json.dumps({"case": case, "outcome": "started"}), flush=True)
                try:
                    call(**{param: value})
                    outcome, message = "returned", ""
                except Exception as e:  # the parent judges the type
                    outcome = ("ValueError" if isinstance(e, ValueError) else
                               "TypeError" if isinstance(e, TypeError) else type(e).__name__)
                    message = str(e)
                print(json.dumps({"case": case, "outcome": outcome, "message": message}), flush=True)
    print(json.dumps({"case": "done", "outcome": "done"}), flush=True)
    '''
)


def test_every_function_refuses_hostile_arguments_without_crashing(tmp_path):
    env = dict(os.environ)
    child = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path)], capture_output=True,
                           text=True, env=env, timeout=600)
    lines = [json.loads(line) for line in child.stdout.splitlines() if line.startswith("{")]
    last = lines[-1]["case"] if lines else "(none)"
    assert child.returncode == 0, (
        f"the interpreter died (status {child.returncode}) in {last}: {child.stderr[-2000:]}")
    assert lines and lines[-1]["case"] == "done", f"stopped after {last}"
    results = [r for r in lines if r["outcome"] not in ("started", "done")]
    assert len(results) > 300  # every function, every argument, several values each
    bad = [r for r in results if r["outcome"] not in ("ValueError", "TypeError")]
    assert not bad, "\n".join(f"{r['case']}: {r['outcome']} {r.get('message', '')[:200]}"
                              for r in bad)
    long = [r for r in results if len(r["message"]) > 400 or "\n" in r["message"]]
    assert not long, "\n".join(f"{r['case']}: {r['message'][:500]}" for r in long)
    empty = [r for r in results if not r["message"].strip()]
    assert not empty, [r["case"] for r in empty]


def octahedron():
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return V, F


def test_numpy_scalars_and_lists_are_numbers_and_meshes():
    V, F = octahedron()
    reference = asperity.roughness(V, F, scale=0.05)
    for scale in (np.float32(0.05), np.float64(0.05), np.array(0.05)[()]):
        r = asperity.roughness(V, F, scale=scale, iterations=np.int64(5), threads=np.int32(1))
        assert r.scale == pytest.approx(0.05, rel=1e-7)
    same = asperity.roughness(V.tolist(), F.tolist(), scale=0.05)
    assert np.array_equal(same.roughness, reference.roughness)
    several = asperity.roughness(V, F, scale=[np.float32(0.05), 0.1])
    assert [m.scale for m in several] == [pytest.approx(0.05), 0.1]


def test_the_library_message_and_range_reach_python():
    V, F = octahedron()
    with pytest.raises(ValueError, match=r"threads must be in \[0, 1024\].*got 100000"):
        asperity.roughness(V, F, threads=100000)
    with pytest.raises(ValueError, match=r"scale must be in \[1e-06, 0.25\].*got 1e-300"):
        asperity.roughness(V, F, scale=1e-300)
    with pytest.raises(ValueError, match="too large"):
        asperity.roughness(V, F, scale=10**400)
    with pytest.raises(ValueError, match="at least one scale"):
        asperity.batch(["x.off"], "out", scales=[])
    with pytest.raises(ValueError, match=r"\[0, 255\].*300.7"):
        asperity.write_ply("x.ply", V, F, colors=np.full((len(V), 3), 300.7))
    with pytest.raises(ValueError, match="must end in .png"):
        asperity.render("x.jpg", V, F, np.zeros(len(V)))
    with pytest.raises(ValueError, match="'all' stands alone"):
        asperity.render("x.png", V, F, np.zeros(len(V)), views=["all", "front"])
    with pytest.raises(ValueError, match=r"\(low, high\)"):
        asperity.render("x.png", V, F, np.zeros(len(V)), range=(0, 1, 2))
    with pytest.raises(TypeError, match="fields: a key must be a str, got int"):
        asperity.write_ply("x.ply", V, F, fields={1: np.zeros(len(V))})


def test_a_long_list_as_a_mesh_gets_a_short_message():
    rows = [[float(i), 0.0] for i in range(100000)]  # ragged: two coordinates
    with pytest.raises((TypeError, ValueError)) as e:
        asperity.roughness(rows, [[0, 1, 2]])
    assert len(str(e.value)) < 200
    with pytest.raises(TypeError) as e:  # a wrong type elsewhere: the list is not printed
        asperity.roughness([[float(i), i % 7, i % 3] for i in range(100000)], [[0, 1, 2]],
                           threads="x")
    assert len(str(e.value)) < 200


def test_non_finite_values_are_magenta_and_left_out_of_the_colour_range():
    ramp = np.linspace(0, 1, 101)
    plain = asperity.colorize(ramp)
    for bad in (np.inf, -np.inf, np.nan):
        values = ramp.copy()
        values[50] = bad
        c = asperity.colorize(values)
        assert tuple(c[50]) == (255, 0, 255)
        # The finite values keep their colours (the percentiles move by less than one step).
        others = np.delete(c, 50, axis=0).astype(int) - np.delete(plain, 50, axis=0)
        assert np.abs(others).max() <= 2
        assert not np.array_equal(c[0], c[100])  # one inf used to paint all one colour


def test_a_default_beyond_1024_threads_is_restored_not_refused(tmp_path):
    # OMP_NUM_THREADS above kMaxThreads: a call with threads= sets its count and must be able to
    # set the default back (before, a refusal there would have aborted the interpreter).
    code = textwrap.dedent(
        """
        import sys, numpy as np, asperity
        V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
        F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                      [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
        r = asperity.roughness(V, F, threads=2)
        asperity.write_mesh(sys.argv[1] + "/o.off", V, F)
        b = asperity.batch([sys.argv[1] + "/o.off"], sys.argv[1] + "/b", threads=2)
        print(r.stats["max"] >= 0, b[0]["status"])
        """
    )
    env = dict(os.environ, OMP_NUM_THREADS="1500")
    child = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                           text=True, env=env, timeout=300)
    assert child.returncode == 0, child.stderr[-2000:]
    assert child.stdout.split() == ["True", "ok"]
