// The descriptions of the commands of `asperity` (runs/command_text.h).

#include "asperity/runs/command_text.h"

#include <utility>

namespace asperity::cli {

std::string_view command_description(std::string_view command) {
  static constexpr std::pair<std::string_view, std::string_view> kText[] = {
      {"asperity",
       "asperity " ASPERITY_VERSION R"( - local roughness of triangle meshes (Lavoue 2009)

usage:
  asperity roughness INPUT -o OUT.ply [options]   roughness map (PLY with colours, CSV, JSON)
  asperity curvature INPUT -o OUT.ply [options]   normal-cycle principal curvatures
  asperity info INPUT [--json FILE]               what the file holds and what is wrong with it
  asperity compare REF TEST --metric M [options]  msdm, msdm2, rms or hausdorff distance
  asperity mask-noise INPUT -o OUT --on rough|smooth --rms R
                                                  noise on one roughness class at equal RMS
  asperity experiment masking|simplification|estimators|watermark|compression MESH... -o DIR
                                                  the paper's evaluation experiments
  asperity segment INPUT -o OUT.ply [--regions K]  regions of similar roughness (VSA)
  asperity watermark embed INPUT -o OUT --key K   roughness-adaptive spectral watermark
  asperity watermark extract ORIGINAL SUSPECT --key K
                                                  the 64 bits (non-blind)
  asperity attack INPUT -o OUT --noise E|...      seeded attacks on a watermarked mesh
  asperity render INPUT -o OUT.png [--view V]      picture of a map (PNG, colour bar)
  asperity report INPUT... -o OUT.html             interactive page of the maps (three.js)
  asperity batch INPUT... -o DIR [--jobs N]       maps of many meshes, summary, resumable
  asperity tile INPUT -o OUT.csv --dir DIR        one big mesh in exact tiles, resumable
  asperity compress INPUT -o OUT.asp [--mode M]   roughness-adaptive mesh codec
  asperity decompress IN.asp -o OUT.ply           decode an .asp stream
  asperity experiment compression MESH... -o DIR  the codec against Draco and meshoptimizer
  asperity COMMAND --help                         the options of a command
  asperity --version

Inputs: OFF, PLY (ASCII/binary), OBJ, STL (ASCII/binary).
Lengths are fractions of L, the largest side of the bounding box, unless named -absolute.
Exit codes: 0 success, 1 internal error, 2 bad input or usage.
)"},
      {"roughness",
       R"(Local roughness R(v) = max(0, kav(v) - kav(v_s)) of Lavoue 2009, in units of 1/L, or one
of the rival estimators (docs/estimators.md). Writes a binary PLY with float vertex
properties `scalar_roughness` (CloudCompare's field `roughness`) and `quality` (the same
values; MeshLab colours by quality) and uint8 red/green/blue (viridis, clamped to the 1st-99th percentiles).
)"},
      {"curvature",
       R"(Normal-cycle principal curvatures integrated over a ball, in inverse input units (a sphere
of radius r gives 1/r). Writes a binary PLY with float `kmin`, `kmax`, `quality` (= kmax)
and viridis colours of kmax.
)"},
      {"info",
       R"(Prints the counts of vertices and faces, the bounding box, the mean edge length h (absolute
and as a fraction of L) with the scale that --scale auto would choose, and what is unusual:
unreferenced and duplicate vertices, degenerate and duplicate faces (relative to L),
boundary edges and loops, non-manifold edges and vertices, connected components, Euler
characteristic.
)"},
      {"compare",
       R"(Distance between a reference mesh and a distorted version of it. Prints "METRIC VALUE".
Identical meshes give exactly 0 for every metric. Non-manifold input is refused.

metrics:
  msdm        Lavoue et al. 2006 (needs identical connectivity and vertex order), in [0, 1)
  msdm2       Lavoue 2011, multiscale, any connectivity (each vertex matched to the closest
              point of the other surface), in [0, 1); symmetric by default
  rms         symmetric RMS surface distance (sampled on both surfaces; the larger of the two
              directions), in units of L (largest bounding-box side of REFERENCE)
  hausdorff   symmetric Hausdorff surface distance, in units of L
)"},
      {"mask-noise",
       R"(The masking corpus of Lavoue 2009 (section 4.4.1): 2-means on the roughness map splits the
vertices into a rough and a smooth class; uniform noise U(-a, a) is added to each coordinate
of the chosen class only, with a set so that the RMS displacement over all vertices is R.
OUT keeps the connectivity and vertex order (.off, .obj, .ply or .stl).
)"},
      {"segment",
       R"(Variational shape approximation driven by roughness (Lavoue 2009 section 5.2): connected
regions of similar mean roughness, then regions above the size cap split in connected halves.
Writes a binary PLY with a float vertex property `scalar_region` (majority of the incident faces)
and a colour per region.
)"},
      {"watermark",
       R"(Ohbuchi's spectral watermark, 64 bits repeated in every roughness region (eigenvectors of
each region's Kirchhoff Laplacian, chip rate floor((n_j - 1) / 64), keyed +-1 chips).
Extraction is non-blind: it needs the original (same vertices and faces) and the key, and
prints the 64 bits as 16 hex digits (bit k = bit k of the number).
)"},
      {"render",
       R"(A picture of a per-vertex field, lit and smooth-shaded, with a colour bar, rendered in
software (no GPU or display needed; the same input gives the same PNG bytes). INPUT is a
PLY written by asperity (or any PLY with the named float vertex property), or any mesh,
whose roughness map is then computed first with the options of asperity roughness.
)"},
      {"report",
       R"(One HTML file that opens from disk in any browser with WebGL, with no network and no server:
an interactive 3-D view of each mesh coloured by its maps (drag to rotate, wheel to zoom;
choice of mesh, field, eps and colour map), the histogram and colour bar of the shown field,
its statistics, and the parameters and timings of the run. Each INPUT is a PLY written by
asperity (all its scalar vertex properties are shown, and NAME.json beside NAME.ply, as
`asperity roughness --json` writes it, fills the run table), or any mesh, whose roughness map
is then computed with the options below (fields roughness, kmax, kav, kmax_smoothed,
kav_smoothed; with several scales, one field roughness_EPS per scale). Positions and values
are stored with 16 bits each and compressed: about 11 bytes per vertex for the mesh and one
field.
)"},
      {"batch",
       R"(The roughness map of every mesh: DIR/NAME.ply (as asperity roughness writes it; with several
scales one field roughness_EPS per scale, `quality` and the colours follow the first) and
DIR/NAME.json (statistics per scale, timings), NAME being the input's file name without its
extension (made unique with _2, _3, ...). DIR/summary.csv and DIR/summary.jsonl list every
mesh: status (ok, skipped: done by an earlier run, failed), vertices, faces, seconds, and
max, mean and p99 of each scale. A mesh that fails is reported and the others go on; the
exit status is 2 when any failed. Re-running the same command skips the meshes whose
outputs are complete for the same options (resumable after a kill).
)"},
      {"tile",
       R"(One mesh too big for one process, in exact tiles: splits INPUT into DIR (unless DIR holds a
manifest), runs every tile without a result (--jobs processes at a time), then writes the map
in input order. The cores are bit-identical to one `asperity roughness` run (docs/algorithms.md,
"Tiles"); a killed run resumes from the tiles done. The steps: tile split, tile run, tile stitch.
)"},
      {"tile split",
       R"(Writes the exact tiles of INPUT and a manifest into DIR. A binary PLY is streamed (any other
format is read whole once); the splitter's memory is bounded by the tile size, not the mesh.
)"},
      {"tile run",
       R"(Computes one tile of DIR (--tile K), or every tile without a result; a tile whose result
exists is not computed again.
)"},
      {"tile stitch",
       R"(Writes the map of DIR's tiles in input order without holding the mesh: OUT.csv (the bytes
of `roughness --csv`) or OUT.ply (binary: positions, faces, roughness, kmax, kav,
kmax_smoothed, kav_smoothed).
)"},
      {"compress",
       R"(Encodes a triangle mesh with asperity's codec (docs/compression.md, byte layout in
docs/bitstream.md): single-rate connectivity coding, prediction on one global integer grid
over L (the largest bounding-box side), a per-vertex quantization step, adaptive range
coding. Unreferenced vertices and faces with a repeated vertex are dropped; non-manifold
edges and vertices are cut open (a warning says how many). Prints a one-line summary.
)"},
      {"decompress",
       R"(Decodes a stream written by asperity compress. A malformed, truncated or corrupt stream is
refused with a one-line error (exit code 2) and no output is written.
)"},
      {"experiment",
       R"(The evaluation experiments of Lavoue 2009. Each writes report.md (Markdown tables),
results.json and SVG plots into DIR (created if missing); a failed run leaves nothing.

experiments:
  masking MESH...          Table I: noise on the rough vs the smooth class at equal RMS;
                           MSDM, MSDM2 and RMS surface distance of each version
  simplification MESH...   Fig. 11: estimators on meshoptimizer simplifications
  estimators MESH          Fig. 10: PLY maps and histograms of every estimator
  watermark MESH...        Fig. 19: robustness of the uniform vs roughness-adaptive
                           spectral watermark to noise and non-uniform scaling
  compression MESH...      §5.1: the roughness-adaptive codec against Draco and
                           meshoptimizer (sizes, times, errors, MSDM2, rate-distortion)
  watermark-benchmark MESH...  the watermark on the SMI 2010 benchmark's protocols and
                           attacks (BER per attack and level, MRMS, MSDM)

asperity experiment NAME --help gives the options of one experiment.
)"},
      {"experiment masking",
       R"(For every mesh and RMS level: 2-means on the Lavoue 2009 roughness map, uniform noise on the
rough class and, separately, on the smooth class, both scaled to the same RMS vertex
displacement (asperity mask-noise); then MSDM, MSDM2 (symmetric) and the symmetric RMS
surface distance of each version against the original. "masking" is yes when the metric is
lower for the rough-noised version. Meshes must be manifold.
)"},
      {"experiment simplification",
       R"(Simplifies every mesh with meshoptimizer's edge-collapse simplifier (meshopt_simplify, from
the original each time) to each target vertex count, then computes lavoue2009 and the rival
estimators on every level: max, 99th percentile and their variation in % relative to the
first level, plus one histogram per estimator over the levels.
)"},
      {"experiment estimators",
       R"(Computes lavoue2009 and the five rival estimators (gl, m1, m2, curvature-variance, fmpd) on
one mesh; writes one PLY map per estimator (float `roughness` and `quality`, viridis colours
clamped to the 1st-99th percentiles), histograms and a table of statistics.
)"},
      {"experiment watermark",
       R"(Fig. 19 of Lavoue 2009: robustness of the spectral watermark (asperity watermark embed) with
the uniform strength alpha and the roughness-adaptive strength alpha_a (eq. 13). For every
mesh the roughness, the segmentation and the spectral basis are computed once; for every
scheme the RMS vertex displacement and the symmetric MSDM2 of the watermarked mesh (first
trial) are reported, and for every attack level (uniform noise U(-E, E), non-uniform scaling
[1 - S, 1 + S] per axis) the mean correlation (%) between embedded and extracted marks over
the trials (random 64-bit marks, keys and attack seeds drawn from --seed; each trial uses
the same attack seed for every scheme and level). Meshes must be manifold.
)"},
      {"experiment watermark-benchmark",
       R"(The watermark on the protocols of Wang et al. (SMI 2010): alpha set by the MRMS (geometric)
or MSDM (perceptual) bound, BER after the benchmark's attacks (docs/watermarking.md).
)"},
      {"experiment compression",
       R"(Compares asperity's codec with Draco and meshoptimizer on every mesh. asperity: static 10
and 11 bits, two-level 11/9, continuous 11/9, and rate-distortion sweeps (static 8-12 bits;
two-level 11/8, 11/9, 11/10, 10/8; continuous 11/8, 11/9, 11/10). Draco (subprocesses,
positions only): draco_encoder -qp 11 and -qp 10, each with -cl 7 and -cl 10, decoded with
draco_decoder; sizes and times are the ones the tools print. meshoptimizer 0.18: positions
on the same 11-bit grid as uint16 x 4 (8-byte vertices), meshopt_optimizeVertexCache and
meshopt_optimizeVertexFetch, then meshopt_encodeIndexBuffer + meshopt_encodeVertexBuffer
(raw output; it is designed to be compressed further by a general-purpose compressor).
For every variant: bytes, bits per vertex (over the vertices the faces reference), encode
and decode time (decode: best of --repeat runs), the per-vertex error (asperity and
meshoptimizer), the symmetric surface Hausdorff and RMS distances (units of L) and the
symmetric MSDM2 against the original. Writes report.md, results.json and one
rate-distortion plot NAME_rd.svg (bpv against MSDM2) per mesh. Without draco_encoder the
report says so and the Draco rows are left out.
)"},
  };
  for (const auto& [name, text] : kText)
    if (name == command) return text;
  return {};
}

}  // namespace asperity::cli
