"""asperity: where a 3D surface can hide distortion.

Local roughness of triangle meshes (G. Lavoue, "A Local Roughness Measure for 3D Meshes and
its Application to Visual Masking", ACM TAP 5(4), 2009), the estimators it was compared
with, the MSDM and MSDM2 perceptual metrics, a roughness-adaptive mesh codec and pictures.

Meshes are pairs (V, F): V float64 of shape (n, 3), F int32 of shape (m, 3). Lengths are
fractions of L, the largest side of the bounding box, unless their name ends in _absolute.

    >>> import asperity
    >>> V, F = asperity.read_mesh("lion.off")
    >>> r = asperity.roughness(V, F, scale=0.01)
    >>> r.roughness.max(), r.stats["p99"]
    >>> asperity.write_ply("out.ply", V, F, fields={"roughness": r.roughness})

Errors: ValueError for bad meshes, options out of range (the CLI's ranges) and file contents
(asperity.InvalidInput, asperity.FormatError), TypeError for an argument of the wrong type,
OSError for files that cannot be read or written (asperity.IoError).
"""

from ._asperity import (  # noqa: F401
    Comparison,
    Curvature,
    FormatError,
    InvalidInput,
    IoError,
    Roughness,
    __version__,
    batch,
    batch_mesh,
    batch_names,
    colorize,
    compare,
    compress,
    curvature,
    decompress,
    estimate,
    option_fields,
    read_fields,
    read_mesh,
    render,
    roughness,
    roughness_defaults,
    roughness_fields,
    roughness_option_fields,
    write_batch_summaries,
    write_mesh,
    write_ply,
    write_vtk,
)

__all__ = [
    "Comparison",
    "Curvature",
    "FormatError",
    "InvalidInput",
    "IoError",
    "Roughness",
    "batch",
    "batch_mesh",
    "batch_names",
    "colorize",
    "compare",
    "compress",
    "curvature",
    "decompress",
    "estimate",
    "option_fields",
    "read_fields",
    "read_mesh",
    "render",
    "roughness",
    "roughness_defaults",
    "roughness_fields",
    "roughness_option_fields",
    "write_batch_summaries",
    "write_mesh",
    "write_ply",
    "write_vtk",
]
