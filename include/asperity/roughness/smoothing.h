#pragma once
/// \file smoothing.h
/// \brief Connectivity-independent Taubin smoothing on local windows (Lavoué 2009 §3.4).
///
/// One pass moves every vertex by gamma * s(v), where s(v) is the mean offset from p(v) to
/// the edge points of its window W_eps(v) on the current geometry (eqs. 4-5); one iteration
/// is a pass with gamma = lambda followed by a pass with gamma = mu (Taubin's shrink-free
/// pair). Because the edge points sample the curve where the sphere of radius eps meets the
/// surface, the operator depends on eps, not on the triangulation.

#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <utility>

#include "asperity/core/adjacency.h"
#include "asperity/core/mesh.h"

namespace asperity {

/// How s(v) is formed from the edge points. See docs/algorithms.md for the evidence.
enum class SmoothingVariant {
  /// Eqs. 4-5 to the letter: plain mean of the edge points, full 3D step. Folds irregular
  /// meshes at large eps (tangential drift towards densely triangulated sides).
  Literal,
  /// Default. Each edge point weighted by the length of the intersection curve it stands
  /// for (half of each adjacent curve segment), so the mean is an integral over the curve
  /// rather than a count of crossed edges: no drift towards densely triangulated sides.
  Robust,
  /// Feature-preserving (after Jones, Durand and Desbrun 2003, as the paper's §3.4 proposes):
  /// each edge point x, with the normal n of its crossed edge, predicts p on its own tangent
  /// plane, p + ((x - p).n) n; the step is the mean of these predictions weighted by the
  /// curve weights of Robust and by the influence weight exp(-((x - p).n)^2 / (2 sigma^2)),
  /// sigma = influence * eps. Points across a sharp edge predict p far from where it is and
  /// are ignored, so edges are not rounded; noise whose planes pass near p is averaged away.
  /// Opt-in: on real CAD meshes it does not make edges read as smooth as flat parts, and it
  /// also keeps much real roughness (docs/algorithms.md §3.4b has the measurements). Needs
  /// eps above the edge length: when the window is inside the one-ring, every edge point
  /// lies on a face through p and predicts p itself, so nothing moves.
  FeaturePreserving,
};

/// The names "literal", "robust", "feature" (FeaturePreserving), in enum order: the CLI's
/// --smoothing, the Python module's `smoothing=` and the reports use these.
std::span<const std::pair<std::string_view, SmoothingVariant>> smoothing_variant_names();
/// The names of core/fields.h's name_of / parse.
inline auto enum_names(SmoothingVariant) {
  return smoothing_variant_names();
}

struct SmoothingOptions {
  /// Window radius eps as a fraction of L (largest bounding-box side). Default 0.01;
  /// range (0, 0.5].
  double scale = 0.01;
  /// When > 0, eps in the mesh's own units, overriding `scale`.
  double scale_absolute = 0.0;
  /// Number of (lambda, mu) iterations. Default 5 (the paper); range [0, 1000].
  int iterations = 5;
  double lambda = 0.6307;  ///< shrinking factor, in (0, 1)
  double mu = -0.6732;     ///< inflating factor, in (-1, 0), |mu| > lambda
  SmoothingVariant variant = SmoothingVariant::Robust;
  /// FeaturePreserving only: the influence width sigma as a fraction of eps. Default 0.4
  /// (the most even trade-off of docs/algorithms.md §3.4b); range (0, 10].
  double influence = 0.4;
  /// Keep boundary vertices (on an edge used by one face) in place. Default false: the
  /// paper does not treat boundaries.
  bool fix_boundary = false;
  /// Called after each pass with the fraction of passes done, in (0, 1]; may be empty.
  std::function<void(double)> progress = {};
  /// Threads of the per-vertex loop; 0 (default) = the process setting (set_thread_count).
  /// Results do not depend on it.
  int threads = 0;
  /// Build the windows of 64 consecutive vertices in one shared traversal (default true);
  /// false builds each window alone (the earlier code, kept for benchmarks and tests). The
  /// windows are the same; the sums differ only in order (docs/algorithms.md §3).
  bool shared_windows = true;
};

struct SmoothingResult {
  Positions V;  ///< smoothed positions, same connectivity
  /// Fraction of the non-degenerate faces whose normal turned by more than 90 degrees.
  double flipped_faces_fraction = 0;
  double max_displacement = 0;  ///< largest |p_s - p|, in the mesh's units
};

/// \throws InvalidInput naming the field unless scale_absolute is 0 or a positive finite
/// length, else scale is in (0, 0.5]; iterations in [0, 1000]; lambda in (0, 1), mu in
/// (-1, 0); variant one of smoothing_variant_names(); influence in (0, 10] (FeaturePreserving);
/// threads in [0, kMaxThreads]. smooth_adaptive() calls it.
void validate(const SmoothingOptions& options);
/// The same checks without the scale (compute_roughness() takes eps from its own options);
/// `what` begins the messages.
void validate_passes(const SmoothingOptions& options, const char* what);

/// Adaptive smoothing of the geometry. Parallel per vertex within a pass (Jacobi update),
/// bit-identical for any thread count. A vertex whose window has no edge point (a small
/// component inside the ball, an isolated vertex) does not move.
/// \pre require_valid(mesh). \throws InvalidInput for invalid options.
SmoothingResult smooth_adaptive(const TriMesh& mesh, const Adjacency& adjacency,
                                const SmoothingOptions& options = {});

/// Fraction of faces of `F` non-degenerate in both position sets whose normal turns by more
/// than 90 degrees from `before` to `after`, counted on `threads` threads (0: the process
/// setting; the counts are integers, so the same for any thread count).
double flipped_faces_fraction(const Triangles& F, const Positions& before, const Positions& after,
                              int threads = 0);

}  // namespace asperity
