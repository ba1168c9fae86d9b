"""`asperity batch` past one machine: the same per-mesh outputs, computed by Dask workers.

    python3 -m asperity.dask_batch MESH... -o DIR [--scheduler ADDRESS] [--scale E[,E...]]

Each mesh is one task that runs the asperity module on a worker and writes DIR/NAME.ply (the
same bytes as `asperity batch` writes) and DIR/NAME.json; the client writes DIR/summary.csv
and DIR/summary.jsonl in input order. DIR must be reachable by every worker under the same
path (a shared file system on a real cluster). Without --scheduler a LocalCluster is started
on this machine (--workers processes, one thread each). A failed mesh is reported and the
others go on; the exit status is 2 when any failed. Meshes whose outputs are complete for
the same options are skipped, as by `asperity batch`.

Scheduling, transport and retries are Dask's (distributed); nothing here is a scheduler.
"""

import argparse
import json
import os
import sys
import time

import asperity


def mesh_names(paths):
    """NAME of each input: its file name without extension, characters other than letters,
    digits, '-' and '_' replaced by '_', made unique with _2, _3, ... (as the CLI)."""
    names = []
    for p in paths:
        stem = os.path.splitext(os.path.basename(p))[0]
        n = "".join(c if (c.isascii() and c.isalnum()) or c in "-_" else "_" for c in stem)
        unique, k = n, 2
        while unique in names:
            unique, k = f"{n}_{k}", k + 1
        names.append(unique)
    return names


def g9(x):
    """C's %.9g, the CLI's number format."""
    return "null" if x != x or x in (float("inf"), float("-inf")) else "%.9g" % x


def field_names(scales):
    return ["roughness"] if len(scales) == 1 else ["roughness_" + ("%g" % e) for e in scales]


def fingerprint(options, scales):
    return json.dumps({"options": options, "scales": scales}, sort_keys=True)


def process(path, name, outdir, scales, options):
    """One mesh on a worker: the maps, the two output files, and the summary record."""
    record = os.path.join(outdir, ".asperity-dask", name)
    ply = os.path.join(outdir, name + ".ply")
    js = os.path.join(outdir, name + ".json")
    mark = fingerprint(options, scales)
    try:
        with open(record) as f:
            saved = json.load(f)
        if saved["fingerprint"] == mark and os.path.exists(ply) and os.path.exists(js):
            return dict(saved["row"], status="skipped", seconds=None)
    except (OSError, ValueError, KeyError):
        pass
    start = time.perf_counter()
    try:
        V, F = asperity.read_mesh(path)
        # One call for all scales: the order, the adjacency and a repeated rho are shared.
        maps = asperity.roughness(V, F, scale=list(scales), threads=1, **options)
        names = field_names(scales)
        fields = {n: m.roughness for n, m in zip(names, maps)}
        fields["quality"] = maps[0].roughness
        # Written to temporary names and renamed, the JSON last: a kill leaves no partial file.
        asperity.write_ply(ply, V, F, fields=fields, colors=asperity.colorize(maps[0].roughness),
                           units={n: "1/L" for n in fields})
        row = {"mesh": name, "input": path, "status": "ok", "vertices": int(len(V)),
               "faces": int(len(F))}
        report = {"input": path, "vertices": row["vertices"], "faces": row["faces"],
                  "mean_edge": maps[0].mean_edge}
        for n, e, m in zip(names, scales, maps):
            row[n] = {"scale": e, "max": m.stats["max"], "mean": m.stats["mean"],
                      "p99": m.stats["p99"]}
            report[n] = dict(m.stats, scale=e, curvature_radius=m.curvature_radius,
                             windows_below_ring=int(m.windows_below_ring))
        seconds = time.perf_counter() - start
        report["timings_s"] = {"total": seconds}
        tmp = js + ".tmp-dask"
        with open(tmp, "w") as f:
            json.dump(report, f, indent=2)
            f.write("\n")
        os.replace(tmp, js)
        os.makedirs(os.path.dirname(record), exist_ok=True)
        tmp = record + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"fingerprint": mark, "row": row}, f)
        os.replace(tmp, record)
        return dict(row, seconds=seconds)
    except (ValueError, OSError, MemoryError) as e:
        return {"mesh": name, "input": path, "status": "failed", "error": str(e)}


def csv_quote(s):
    return '"' + str(s).replace('"', '""').replace("\n", " ") + '"'


def write_summary(outdir, rows, scales):
    names = field_names(scales)
    header = "mesh,input,status,vertices,faces"
    for n in names:
        header += f",{n}_max,{n}_mean,{n}_p99"
    lines, jsonl = [header + ",seconds,error"], []
    for r in rows:
        if r["status"] == "failed":
            lines.append(f"{csv_quote(r['mesh'])},{csv_quote(r['input'])},failed,,"
                         + ",,," * len(names) + ",," + csv_quote(r["error"]))
            jsonl.append(json.dumps({"mesh": r["mesh"], "input": r["input"], "status": "failed",
                                     "error": r["error"]}))
            continue
        cells = [csv_quote(r["mesh"]), csv_quote(r["input"]), r["status"], str(r["vertices"]),
                 str(r["faces"])]
        for n in names:
            cells += [g9(r[n]["max"]), g9(r[n]["mean"]), g9(r[n]["p99"])]
        cells += ["" if r.get("seconds") is None else g9(r["seconds"]), ""]
        lines.append(",".join(cells))
        jsonl.append(json.dumps({k: r[k] for k in ["mesh", "input", "status", "vertices", "faces",
                                                   *names, "seconds"] if k in r}))
    for name, text in [("summary.csv", "\n".join(lines) + "\n"),
                       ("summary.jsonl", "\n".join(jsonl) + "\n")]:
        tmp = os.path.join(outdir, name + ".tmp")
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, os.path.join(outdir, name))


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python3 -m asperity.dask_batch",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("inputs", nargs="*", help="mesh files")
    p.add_argument("-o", "--output", required=True, help="output folder (shared by workers)")
    p.add_argument("--list", help="file with one mesh path per line")
    p.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster processes [2]")
    p.add_argument("--scale", default=None, help="eps, or several separated by commas")
    p.add_argument("--radius-rule", default="scale", choices=["scale", "auto", "fixed"])
    p.add_argument("--curvature-radius", type=float, default=None)
    p.add_argument("--smoothing", default="robust", choices=["robust", "literal"])
    p.add_argument("--iterations", type=int, default=None)
    p.add_argument("--fix-boundary", action="store_true")
    p.add_argument("--quiet", action="store_true")
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    inputs = list(args.inputs)
    if args.list:
        with open(args.list) as f:
            inputs += [line.strip() for line in f if line.strip() and not line.startswith("#")]
    if not inputs:
        print("asperity.dask_batch: error: no input mesh", file=sys.stderr)
        return 2
    # Defaults are the module's own (the library's options structs).
    scale_default = asperity.roughness_defaults["scale"]
    scales = [float(s) for s in args.scale.split(",")] if args.scale else [scale_default]
    options = {"radius_rule": args.radius_rule, "smoothing": args.smoothing,
               "fix_boundary": args.fix_boundary}
    if args.curvature_radius is not None:
        options["curvature_radius"] = args.curvature_radius
    if args.iterations is not None:
        options["iterations"] = args.iterations
    outdir = os.path.abspath(args.output)
    os.makedirs(outdir, exist_ok=True)
    names = mesh_names(inputs)
    inputs = [os.path.abspath(p) for p in inputs]

    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = [client.submit(process, p, n, outdir, scales, options, key=f"asperity-{n}",
                                 pure=False) for p, n in zip(inputs, names)]
        done = 0
        for future in as_completed(futures):
            row = future.result()
            done += 1
            if not args.quiet:
                extra = f": {row['error']}" if row["status"] == "failed" else ""
                print(f"asperity.dask_batch [{done}/{len(futures)}] {row['input']}: "
                      f"{row['status']}{extra}", file=sys.stderr)
        rows = [f.result() for f in futures]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    write_summary(outdir, rows, scales)
    failed = sum(r["status"] == "failed" for r in rows)
    if not args.quiet:
        print(f"asperity.dask_batch: {len(rows)} meshes, {failed} failed -> "
              f"{outdir}/summary.csv", file=sys.stderr)
    return 2 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
