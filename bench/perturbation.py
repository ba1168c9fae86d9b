#!/usr/bin/python3
"""Stability of the roughness map under rounding-size perturbations of the input (issue 20).

For each mesh: the map of the positions as read (written back as a double PLY, so every run
reads exactly the same numbers), then of the positions moved by Gaussian noise of SIGMA * L
per coordinate (L = the largest side of the bounding box of the vertices used by faces, the
normalisation length of docs/algorithms.md §1) for each seed, and of the positions rounded to
float32. For every CSV field (roughness, kmax, kav, kav_smoothed) it prints
max |d| / p99(field) and the number of vertices with |d| > 1 % of p99 (the union over the
seeds), p99 being that of the unperturbed field.

  /usr/bin/python3 bench/perturbation.py [--asperity BIN] [--seeds 3] [--sigma 1e-7]
      [--scale 0.01] [--smoothing robust] [--meshes a.off,b.obj] [--work DIR] [--top N]

Needs numpy and the asperity Python module of the same build (for reading and writing
meshes): PYTHONPATH=build-ci/python, or --python DIR. Meshes default to the seven of issue 20
in ../shared/data/meshes. --top N also lists the N vertices of the largest |dR| per mesh
(their index, R before and after, and the minimum area of their faces over the median), to
locate where jumps begin. --reference DIR compares each unperturbed map with the CSV
DIR/<mesh>.csv (another build's output, e.g. the starting commit's), printing the Pearson r
over all vertices and over the vertices that no perturbation moved by more than 1 % of p99
(in this run, nor in the reference's run when --save left DIR/<mesh>_moved.npy), and over the
vertices outside the sliver region (sliver_region below: those whose R the normals of faces
of shape quality |n| / l^2 < 0.01 can reach through k_max and the 2 eps window, docs/
algorithms.md §2, "Slivers"); there it also prints max |dR| / p99 and how many vertices differ
at all in the CSV's digits.
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_MESHES = ["lion_vase_39k.off", "amo_90k.ply", "fandisk_6k.obj", "gargoyle_48k.obj",
                  "bunny_bun_zipper_36k.ply", "armadillo_40k.obj", "venus_50k.off"]
FIELDS = ["roughness", "kmax", "kav", "kav_smoothed"]


def run(binary, mesh_path, csv_path, args):
    cmd = [binary, "roughness", mesh_path, "-o", csv_path + ".ply",
           "--scale", str(args.scale), "--csv", csv_path, "--quiet", "--smoothing", args.smoothing]
    if args.threads:
        cmd += ["--threads", str(args.threads)]
    subprocess.run(cmd, check=True)
    os.unlink(csv_path + ".ply")
    data = np.genfromtxt(csv_path, delimiter=",", names=True)
    return {f: np.asarray(data[f], dtype=float) for f in FIELDS}


def p99(x):
    return float(np.percentile(x, 99))


def sliver_region(V, F, eps):
    """The vertices whose R a change of the slivers' normals can reach: k_max changes at the
    vertices within rho = eps / 2 of an edge of a face of shape quality |n| / l^2 < 0.01 (K),
    and kav(v) reads k_max at the members of its 2 eps window and at the outside ends of
    their edges, so v is in the region when a vertex within 2 eps of it is in K or has a
    neighbour there. Slivers of the smoothed copy (which move kav_s) are not seen here."""
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.linalg.norm(np.cross(b - a, c - b), axis=1)
    l2 = np.maximum.reduce([((b - a) ** 2).sum(1), ((c - b) ** 2).sum(1), ((a - c) ** 2).sum(1)])
    repeated = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    slivers = np.flatnonzero(~repeated & ~(n >= 0.01 * l2))
    k_moved = np.zeros(len(V), dtype=bool)
    for f in slivers:
        for i, j in ((0, 1), (1, 2), (2, 0)):
            p, q = V[F[f, i]], V[F[f, j]]
            d = q - p
            t = np.clip((V - p) @ d / max(d @ d, 1e-300), 0.0, 1.0)
            k_moved |= np.linalg.norm(V - p - t[:, None] * d, axis=1) <= 0.5 * eps * (1 + 1e-4)
    read = k_moved.copy()
    for k in range(3):
        for j in range(3):
            read[F[k_moved[F[:, k]], j]] = True
    region = np.zeros(len(V), dtype=bool)
    for x in np.flatnonzero(read):
        region |= np.linalg.norm(V - V[x], axis=1) <= 2 * eps * (1 + 1e-4)
    return region


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--asperity", default=os.path.join(ROOT, "build-ci", "bin", "asperity"))
    ap.add_argument("--python", default=os.path.join(ROOT, "build-ci", "python"))
    ap.add_argument("--meshes", default=",".join(DEFAULT_MESHES))
    ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data", "meshes"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sigma", type=float, default=1e-7)
    ap.add_argument("--scale", type=float, default=0.01)
    ap.add_argument("--smoothing", default="robust")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--no-float32", action="store_true")
    ap.add_argument("--top", type=int, default=0)
    ap.add_argument("--work", default=None)
    ap.add_argument("--save", default=None, help="keep each unperturbed CSV in DIR/<mesh>.csv")
    ap.add_argument("--reference", default=None)
    args = ap.parse_args()
    sys.path.insert(0, args.python)
    import asperity  # noqa: E402  (the build's module, found through --python)

    work = args.work or tempfile.mkdtemp(prefix="asperity-perturb.")
    os.makedirs(work, exist_ok=True)
    print(f"# sigma {args.sigma:g} L, seeds {args.seeds}, scale {args.scale}, smoothing "
          f"{args.smoothing}, binary {args.asperity}")
    header = ("| mesh | case | " + " | ".join(f"{f} max/p99 | {f} >1%" for f in FIELDS) + " |")
    print(header)
    print("|" + "---|" * (2 + 2 * len(FIELDS)))
    for name in args.meshes.split(","):
        path = name if os.path.isabs(name) else os.path.join(args.data, name)
        stem = os.path.splitext(os.path.basename(path))[0]
        V, F = asperity.read_mesh(path)
        used = np.unique(F)
        L = float((V[used].max(axis=0) - V[used].min(axis=0)).max())
        base_path = os.path.join(work, stem + "_base.ply")
        asperity.write_mesh(base_path, V, F)
        Vb, _ = asperity.read_mesh(base_path)
        assert np.array_equal(Vb, V), "the double PLY must keep the positions exactly"
        base = run(args.asperity, base_path, os.path.join(work, stem + "_base.csv"), args)
        if args.save:
            os.makedirs(args.save, exist_ok=True)
            os.replace(os.path.join(work, stem + "_base.csv"),
                       os.path.join(args.save, stem + ".csv"))
        cases = [(f"seed {s}", np.random.default_rng(s).normal(0.0, args.sigma * L, V.shape))
                 for s in range(1, args.seeds + 1)]
        if not args.no_float32:
            cases.append(("float32", V.astype(np.float32).astype(np.float64) - V))
        moved = np.zeros(len(V), dtype=bool)
        noise_rows = []
        worst_dr = np.zeros(len(V))
        for label, delta in cases:
            p = os.path.join(work, stem + "_p.ply")
            asperity.write_mesh(p, V + delta, F)
            out = run(args.asperity, p, os.path.join(work, stem + "_p.csv"), args)
            stats = []
            for f in FIELDS:
                d = np.abs(out[f] - base[f])
                q = p99(base[f])
                over = d > 0.01 * q if q > 0 else d > 0
                if f == "roughness":
                    moved |= over
                    worst_dr = np.maximum(worst_dr, d)
                stats.append((d.max() / q if q > 0 else float("inf"), int(over.sum()), over))
            noise_rows.append((label, stats))
            print(f"| {stem} | {label} | " +
                  " | ".join(f"{m:.3g} | {c}" for m, c, _ in stats) + " |", flush=True)
        seeds = [r for r in noise_rows if r[0].startswith("seed")]
        if seeds:
            cells = []
            for k in range(len(FIELDS)):
                m = max(r[1][k][0] for r in seeds)
                union = np.zeros(len(V), dtype=bool)
                for r in seeds:
                    union |= r[1][k][2]
                cells.append(f"{m:.3g} | {int(union.sum())}")
            print(f"| {stem} | all seeds | " + " | ".join(cells) + " |", flush=True)
        if args.top:
            area = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]),
                                        axis=1)
            med = float(np.median(area))
            min_area = np.full(len(V), np.inf)
            for k in range(3):
                np.minimum.at(min_area, F[:, k], area)
            for v in np.argsort(-worst_dr)[:args.top]:
                print(f"#   {stem} v{v}: |dR| {worst_dr[v]:.4g}, R {base['roughness'][v]:.4g}, "
                      f"kmax {base['kmax'][v]:.4g}, min face area / median "
                      f"{min_area[v] / med:.3g}")
        if args.save:
            np.save(os.path.join(args.save, stem + "_moved.npy"), moved)
        if args.reference:
            ref_csv = os.path.join(args.reference, stem + ".csv")
            data = np.genfromtxt(ref_csv, delimiter=",", names=True)
            ref = np.asarray(data["roughness"], dtype=float)
            r_all = np.corrcoef(ref, base["roughness"])[0, 1]
            keep = ~moved
            ref_moved = os.path.join(args.reference, stem + "_moved.npy")
            if os.path.exists(ref_moved):
                keep &= ~np.load(ref_moved)
            r_keep = np.corrcoef(ref[keep], base["roughness"][keep])[0, 1]
            print(f"#   {stem}: r against {ref_csv}: {r_all:.6f} (all), {r_keep:.6f} "
                  f"(the {int(keep.sum())} vertices no perturbation moved by > 1 % of p99)")
            far = ~sliver_region(V, F, args.scale * L)
            R = base["roughness"]
            r_far = np.corrcoef(ref[far], R[far])[0, 1] if far.sum() > 1 else float("nan")
            d_far = np.abs(R[far] - ref[far])
            print(f"#   {stem}: outside the sliver region ({int(far.sum())} of {len(V)} "
                  f"vertices): r {r_far:.7f}, max |dR| / p99 {d_far.max() / p99(ref):.3g}, "
                  f"{int((d_far != 0).sum())} differ; all vertices: "
                  f"{int((R != ref).sum())} differ", flush=True)


if __name__ == "__main__":
    main()
