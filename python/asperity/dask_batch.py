"""`asperity batch` past one machine: the library's own per-mesh batch step, run by Dask workers.

    python3 -m asperity.dask_batch MESH... -o DIR [--scheduler ADDRESS] [--scale E[,E...]]
                                   [--option NAME=VALUE ...]

Each mesh is one task that calls asperity.batch_mesh on a worker: the step of `asperity batch`
itself, so DIR/NAME.ply, DIR/NAME.json and the resume record are the bytes `asperity batch`
writes (its timings aside); the client writes DIR/summary.csv and DIR/summary.jsonl in input
order with asperity.write_batch_summaries. DIR must be reachable by every worker under the same
path (a shared file system on a real cluster), and so must the inputs (given as absolute
paths). Without --scheduler a LocalCluster is started on this machine (--workers processes).
A failed mesh is reported and the others go on; the exit status is 2 when any failed. A worker
lost while it computed meshes is reported, and Dask runs those meshes again on another worker.
Meshes whose record matches (same options, same input bytes, same version) are skipped, as by
`asperity batch`. --option NAME=VALUE sets any option that can change a map by its name in
asperity.roughness_option_fields() (smoothing.lambda, path, proxy.edge, ...).

Scheduling, transport and retries are Dask's (distributed); nothing here is a scheduler.
"""

import argparse
import logging
import os
import sys
import uuid

import asperity


def process(path, name, outdir, scales, options, named, threads):
    """One mesh on a worker: the library's batch step (asperity.batch_mesh)."""
    return asperity.batch_mesh(path, name, outdir, scales=scales, threads=threads, options=named,
                               **options)


def parse_option(text, fields):
    """NAME=VALUE of --option as (name, value of the option's type); ValueError when not one."""
    name, sep, value = text.partition("=")
    field = fields.get(name)
    if not sep or field is None:
        raise ValueError(f"--option must be NAME=VALUE with NAME one of {', '.join(fields)}, "
                         f"got '{text}'")
    if field["type"] == "bool":
        if value not in ("true", "false"):
            raise ValueError(f"--option {name}: true or false, got '{value}'")
        return name, value == "true"
    convert = {"int": int, "float": float}.get(field["type"], str)
    try:
        return name, convert(value)
    except ValueError:
        raise ValueError(f"--option {name}: a {field['type']}, got '{value}'") from None


def parse_args(argv):
    d = asperity.roughness_defaults
    p = argparse.ArgumentParser(prog="python3 -m asperity.dask_batch",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("inputs", nargs="*", help="mesh files")
    p.add_argument("-o", "--output", required=True, help="output folder (shared by workers)")
    p.add_argument("--list", help="file with one mesh path per line")
    p.add_argument("--scheduler", help="address of a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster processes [2]")
    p.add_argument("--timeout", type=float, default=60,
                   help="seconds to wait for the scheduler and for a first worker [60]")
    p.add_argument("--scale", default=None,
                   help=f"eps, or several separated by commas [{d['scale']:g}]")
    # The roughness options of `asperity batch`, from the library's field table (spelling,
    # help, default, range), checked by the library (one rule for every door); one not given
    # stays None and is not passed on.
    for f in asperity.roughness_fields:
        if not f["option"] or f["name"] == "scale":
            continue
        if f["type"] == "flag":
            p.add_argument(f["option"], dest=f["name"], action="store_const", const=True,
                           default=None, help=f["help"])
        else:
            p.add_argument(f["option"], dest=f["name"], default=None, metavar=f["option"][2:].upper(),
                           type={"real": float, "integer": int}.get(f["type"], str),
                           help=f["help"].replace("%", "%%"))
    p.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                   help="any option of asperity.roughness_option_fields(), e.g. smoothing.lambda=0.5")
    p.add_argument("--threads", type=int, default=1,
                   help="threads of each task [1]; 0 = all cores of its worker")
    p.add_argument("--quiet", action="store_true")
    return p.parse_args(argv)


def fail(message):
    print(f"asperity.dask_batch: error: {message}", file=sys.stderr)
    return 2


def worker_command(address):
    """How to start a worker that imports this asperity."""
    package = os.path.dirname(os.path.dirname(os.path.abspath(asperity.__file__)))
    return (f"PYTHONPATH={package} {sys.executable} -m distributed.cli.dask_worker "
            f"{address or 'SCHEDULER'}")


def check_workers(client, address):
    """None, or why the workers cannot run the tasks (one line)."""
    found = client.run(eval, "__import__('asperity').__version__", on_error="return")
    for worker, version in sorted(found.items()):
        if isinstance(version, BaseException):
            return (f"worker {worker} cannot import asperity ({type(version).__name__}: "
                    f"{version}); start the workers with the interpreter and PYTHONPATH that "
                    f"import it: {worker_command(address)}")
        if version != asperity.__version__:
            return (f"worker {worker} has asperity {version}, this client {asperity.__version__}; "
                    f"start the workers with this one: {worker_command(address)}")
    return None


def lost_workers(client, keys):
    """One line per worker the scheduler removed while it ran some of `keys`."""
    lines = []
    for _, event in client.get_events("all"):
        if not isinstance(event, dict) or event.get("action") != "remove-worker":
            continue
        lost = sorted(keys[k] for k in event.get("processing-tasks", ()) if k in keys)
        if lost:
            lines.append(f"worker {event.get('worker', '?')} was lost while it computed "
                         f"{', '.join(lost)}; Dask ran them again")
    return lines


def main(argv=None, task=process):
    """The command; `task` is what each mesh runs (process; the tests give one that fails)."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    inputs = list(args.inputs)
    if args.list:
        with open(args.list) as f:
            inputs += [line.strip() for line in f if line.strip() and not line.startswith("#")]
    if not inputs:
        return fail("no input mesh")
    try:
        scales = ([float(s) for s in args.scale.split(",")] if args.scale
                  else [asperity.roughness_defaults["scale"]])
    except ValueError:
        return fail(f"--scale must be numbers separated by commas, got '{args.scale}'")
    options = {f["name"]: getattr(args, f["name"]) for f in asperity.roughness_fields
               if f["option"] and f["name"] != "scale"
               and getattr(args, f["name"]) is not None}
    fields = {f["name"]: f for f in asperity.roughness_option_fields()}
    try:
        named = dict(parse_option(text, fields) for text in args.option)
    except ValueError as e:
        return fail(str(e))
    outdir = os.path.abspath(args.output)
    names = asperity.batch_names(inputs)
    inputs = [os.path.abspath(p) for p in inputs]

    from dask.distributed import Client, LocalCluster, as_completed

    # A client shut down on a loaded machine can leave a connection attempt's TimeoutError in
    # a future nobody awaits, which asyncio logs as "Future exception was never retrieved"
    # after our own one-line report. Every failure this command can meet is reported above
    # or below by a line of its own; asyncio's garbage-collection report adds nothing.
    logging.getLogger("asyncio").setLevel(logging.CRITICAL)

    cluster = client = None
    try:
        if args.scheduler:
            try:
                client = Client(args.scheduler, timeout=args.timeout)
            except (OSError, TimeoutError) as e:
                return fail(f"cannot reach the scheduler at {args.scheduler} within "
                            f"{args.timeout:g} s ({type(e).__name__}); is dask-scheduler "
                            f"running there?")
            except ValueError as e:  # Dask's parser: an unknown scheme, a port that is no number
                return fail(f"--scheduler {args.scheduler} is not a scheduler address ({e}); "
                            f"give one such as tcp://host:8786")
        else:
            cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        try:
            client.wait_for_workers(1, timeout=args.timeout)
        except TimeoutError:
            return fail(f"no Dask worker joined the scheduler at {client.scheduler.address} "
                        f"within {args.timeout:g} s; start some: "
                        f"{worker_command(client.scheduler.address)}")
        problem = check_workers(client, client.scheduler.address)
        if problem:
            return fail(problem)
        # Keys of this run only: a scheduler that lives on keeps the events of earlier runs.
        run = uuid.uuid4().hex[:12]
        futures = [client.submit(task, p, n, outdir, scales, options, named, args.threads,
                                 key=f"asperity-{n}-{run}", pure=False)
                   for p, n in zip(inputs, names)]
        index = {f.key: i for i, f in enumerate(futures)}
        rows = {}
        for future in as_completed(futures):
            i = index[future.key]
            try:
                row = future.result()
            except ValueError as e:  # invalid options: the same for every mesh
                return fail(str(e))
            except Exception as e:  # e.g. KilledWorker: its worker was lost too often
                row = {"input": inputs[i], "name": names[i], "status": "failed",
                       "error": f"{type(e).__name__}: {e}", "seconds": 0.0,
                       "summary_row": "", "summary_line": ""}
            rows[i] = row
            if not args.quiet:
                extra = f": {row['error']}" if row["status"] == "failed" else ""
                print(f"asperity.dask_batch [{len(rows)}/{len(futures)}] {row['input']}: "
                      f"{row['status']}{extra}", file=sys.stderr)
        rows = [rows[i] for i in range(len(futures))]
        for line in lost_workers(client, {k: names[i] for k, i in index.items()}):
            print(f"asperity.dask_batch: {line}", file=sys.stderr)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    asperity.write_batch_summaries(outdir, rows, scales)
    failed = sum(r["status"] == "failed" for r in rows)
    if not args.quiet:
        print(f"asperity.dask_batch: {len(rows)} meshes, {failed} failed -> "
              f"{outdir}/summary.csv", file=sys.stderr)
    return 2 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
