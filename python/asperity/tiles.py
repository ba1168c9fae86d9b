"""One mesh too big for one process, in exact tiles (docs/algorithms.md, "Tiles").

The mesh is split once into tiles on a directory every worker can read; each tile is one task
(a Dask task on a cluster, or a local process), reading only its tile and writing its cores'
fields; the stitch writes the map in input order. The cores are bit-identical to one
`asperity roughness` run, and a run resumes from the tiles already done.

    >>> from dask.distributed import Client
    >>> import asperity.tiles
    >>> asperity.tiles.run("city.ply", "city.csv", "/shared/city_tiles", scale=0.01,
    ...                    tile_vertices=2_000_000, client=Client("tcp://scheduler:8786"))
"""

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

from ._asperity import tile_count, tile_run, tile_split, tile_stitch  # noqa: F401


def _run_one(directory, k):
    return tile_run(directory, k)


def run(input, output, directory, client=None, workers=None, **split_options):
    """Splits `input` into `directory` (unless it holds this request's split already), runs
    every tile without a result, as tasks on the Dask `client` or in `workers` local processes
    (default: the CPU count), then writes `output` (.csv or .ply). `split_options`: scale, tiles,
    tile_vertices, displacement, width, fix_boundary (tile_split). Returns the tile count."""
    directory = os.fspath(directory)
    # A directory holding the split of this same request is resumed; of another request
    # (input file, its size or time, an option), refused with a ValueError.
    tile_split(input, directory, **split_options)
    n = tile_count(directory)
    if client is not None:
        # One task per tile; pure=False: a re-run after a failure must run again.
        futures = client.map(_run_one, [directory] * n, range(n), pure=False)
        client.gather(futures)
    else:
        # Spawned, not forked: a child forked from a process that has run OpenMP loops
        # (libgomp) or Dask's threads can hang.
        spawn = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count(), mp_context=spawn) as pool:
            list(pool.map(_run_one, [directory] * n, range(n)))
    tile_stitch(directory, output)
    return n
