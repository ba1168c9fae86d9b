#include "asperity/roughness/smoothing.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"
#include "roughness/shared_window.h"
#include "roughness/window_geometry.h"

namespace asperity {
namespace {

// s(v) of eqs. 4-5 for the window of the vertex at p, reached through `win` (its edge points
// and the curve weight of each). Literal: the plain mean of the edge points. Curve-weighted:
// inside a face crossed by the sphere the curve enters through one crossing edge and leaves
// through the other, so the edge points are the vertices of the polyline where the sphere
// meets the surface; weighting each by half of its two segments (curve_weight) turns the mean
// into the trapezoidal integral over that curve, which no longer depends on how many edges
// happen to cross it.
// Feature-preserving (sigma > 0): each edge point x also predicts p on the tangent plane of
// its crossed edge (normal n: the sum of the two faces' area normals), and the step is the
// mean offset ((x - p).n) n of those predictions, weighted by the curve weight and by the
// influence exp(-((x - p).n)^2 / (2 sigma^2)) (Jones, Durand and Desbrun 2003, on the
// window's intersection curve instead of on all nearby triangles).
template <class WindowView>
Eigen::Vector3d window_step(const WindowView& win, const Positions& P, const Triangles& F,
                            const Adjacency& adj, const Eigen::Vector3d& p, bool curve,
                            double sigma) {
  const std::span<const EdgePoint> ep = win.edge_points();
  if (ep.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), weighted = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted = Eigen::Vector3d::Zero();
  double total = 0, influence_total = 0;
  const bool feature = sigma > 0;
  const double inv_2s2 = feature ? 1.0 / (2 * sigma * sigma) : 0;
  for (size_t i = 0; i < ep.size(); ++i) {
    const EdgePoint& e = ep[i];
    const Eigen::Vector3d a = position(P, e.inside);
    const Eigen::Vector3d x = a + e.t * (position(P, e.outside) - a);
    mean += x;
    if (!curve) continue;
    const double weight = win.curve_weight(i, x);
    weighted += weight * x;
    total += weight;
    if (!feature) continue;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (const int32_t f : adj.edge_faces[e.edge]) {
      if (f < 0) continue;
      const Eigen::Vector3d q0 = position(P, F(f, 0));
      normal += (position(P, F(f, 1)) - q0).cross(position(P, F(f, 2)) - q0);
    }
    const double length = normal.norm();
    if (!(length > 0)) continue;
    const Eigen::Vector3d n = normal / length;
    const double d = (x - p).dot(n);
    const double w_e = weight * std::exp(-d * d * inv_2s2);
    predicted += w_e * d * n;
    influence_total += w_e;
  }
  // Every prediction far from p (all across features): no evidence for a move.
  if (feature)
    return influence_total > 0 ? Eigen::Vector3d(predicted / influence_total)
                               : Eigen::Vector3d::Zero();
  mean /= static_cast<double>(ep.size());
  if (curve && total > 0) return weighted / total - p;
  return mean - p;
}

// The point where the edge from `inside` (in the ball of centre p) to `outside` leaves it.
Eigen::Vector3d crossing_point(const Positions& P, const Eigen::Vector3d& p, double r2,
                               int32_t inside, int32_t outside) {
  const Eigen::Vector3d a = position(P, inside), d = position(P, outside) - a, f = a - p;
  return Eigen::Vector3d(a + detail::sphere_exit(f.x(), f.y(), f.z(), d.x(), d.y(), d.z(), r2) * d);
}

// The third vertex of face f of the edge (a, b), or -1 when f repeats an index.
int32_t third_vertex(const Triangles& F, int32_t f, int32_t a, int32_t b) {
  const auto c = static_cast<int32_t>(int64_t{F(f, 0)} + F(f, 1) + F(f, 2) - a - b);
  return c == a || c == b ? -1 : c;
}

// Half the length of the curve segment of edge point x (on the edge a -> b, a a member) in
// face f with third vertex c: the other crossing edge is (c, b) when c is a member, else
// (a, c); its point is recomputed, so no per-edge table is needed.
template <class IsMember>
double half_segment(const Positions& P, const Eigen::Vector3d& p, double r2, int32_t a, int32_t b,
                    int32_t c, const Eigen::Vector3d& x, const IsMember& is_member) {
  const Eigen::Vector3d y =
      is_member(c) ? crossing_point(P, p, r2, c, b) : crossing_point(P, p, r2, a, c);
  return 0.5 * (y - x).norm();
}

// The window of one centre, from WindowBuilder.
struct OneCentreWindow {
  const Window& w;
  const WindowBuilder& builder;
  const Positions& P;
  const Triangles& F;
  const Adjacency& adj;
  const Eigen::Vector3d& p;
  double r2;
  std::span<const EdgePoint> edge_points() const { return w.edge_points; }
  double curve_weight(size_t i, const Eigen::Vector3d& x) const {
    const EdgePoint& e = w.edge_points[i];
    double weight = 0;
    for (const int32_t f : adj.edge_faces[e.edge]) {
      if (f < 0) continue;
      const int32_t c = third_vertex(F, f, e.inside, e.outside);
      if (c < 0) continue;
      weight += half_segment(P, p, r2, e.inside, e.outside, c, x,
                             [&](int32_t v) { return builder.is_member(v); });
    }
    return weight;
  }
};

// Curve weights of one lane of a SharedWindowBuilder, computed for all its edge points at
// once. The two edge points of a crossed face are paired by the face (a small hash table), so
// the other crossing point of OneCentreWindow::curve_weight is looked up instead of recomputed:
// it is this window's own edge point on that edge, the same bits (the same sphere_exit and
// interpolation of the same coordinates). Each edge point then adds 0.5 |y - x| for its faces
// in their order, as OneCentreWindow does, so every weight is the same to the bit. A face that
// only one of its crossing edges lists (beyond the first two faces of a non-manifold edge) is
// recomputed.
class LaneCurveWeights {
 public:
  void compute(const detail::SharedWindowBuilder& builder, int lane, const Positions& P,
               const Triangles& F, const Adjacency& adj, const Eigen::Vector3d& p, double r2) {
    const std::span<const EdgePoint> ep = builder.edge_points(lane);
    const size_t n = ep.size();
    weights_.resize(n);
    points_.resize(n);
    partner_.resize(2 * n + 1);  // + 1: where an unmatched entry writes
    size_t size = 64;
    while (size < 8 * n) size *= 2;
    if (table_.size() < size || ++epoch_ == 0) {
      table_.assign(std::max(size, table_.size()), Entry{0, 0, 0});
      epoch_ = 1;
    }
    const auto mask = static_cast<uint32_t>(table_.size() - 1);
    const int shift = 32 - std::countr_zero(static_cast<uint32_t>(table_.size()));
    const auto dummy = static_cast<int32_t>(2 * n);
    for (size_t i = 0; i < n; ++i) {
      const EdgePoint& e = ep[i];
      const Eigen::Vector3d a = position(P, e.inside);
      points_[i] = a + e.t * (position(P, e.outside) - a);
      for (int k = 0; k < 2; ++k) {
        const auto me = static_cast<int32_t>(2 * i + k);
        const int32_t f = adj.edge_faces[e.edge][k];
        if (f < 0 || third_vertex(F, f, e.inside, e.outside) < 0) {
          partner_[me] = -2;  // no segment
          continue;
        }
        uint32_t h = (static_cast<uint32_t>(f) * 0x9E3779B1u) >> shift;
        // One branch, rarely taken (the table is at most a quarter full): found and empty
        // are equally likely, so they must not be told apart by a branch.
        while ((table_[h].epoch == epoch_) & (table_[h].face != f)) h = (h + 1) & mask;
        // Pair with the entry found, or become the face's first entry: selected with masks,
        // since the compiler would branch on `found` otherwise.
        Entry& slot = table_[h];
        const int32_t found = -static_cast<int32_t>(slot.epoch == epoch_);  // all ones or 0
        const int32_t other = (slot.entry & found) | ~found;                // or -1
        partner_[me] = other;
        partner_[dummy + ((other - dummy) & found)] = me;
        slot = {f, me + ((other - me) & found), epoch_};
      }
    }
    // Each edge point adds its own halves in the order of its faces, as OneCentreWindow does
    // (each segment is measured from both ends, to the same bits, rather than told apart
    // with an unpredictable branch).
    for (size_t i = 0; i < n; ++i) {
      double weight = 0;
      for (size_t k = 0; k < 2; ++k) {
        const int32_t other = partner_[2 * i + k];
        if (other >= 0) {
          weight += 0.5 * (points_[static_cast<size_t>(other) / 2] - points_[i]).norm();
        } else if (other == -1) {
          const EdgePoint& e = ep[i];
          const int32_t f = adj.edge_faces[e.edge][k];
          weight +=
              half_segment(P, p, r2, e.inside, e.outside, third_vertex(F, f, e.inside, e.outside),
                           points_[i], [&](int32_t v) { return builder.is_member(lane, v); });
        }
      }
      weights_[i] = weight;
    }
  }
  double operator[](size_t i) const { return weights_[i]; }

 private:
  struct Entry {
    int32_t face, entry;
    uint32_t epoch;
  };
  std::vector<Entry> table_;
  uint32_t epoch_ = 0;
  std::vector<int32_t> partner_;  // per (edge point, face): the matching entry, -1, -2
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> weights_;
};

// The window of one lane of a SharedWindowBuilder, with its curve weights.
struct SharedLaneWindow {
  const detail::SharedWindowBuilder& builder;
  int lane;
  const LaneCurveWeights& weights;
  std::span<const EdgePoint> edge_points() const { return builder.edge_points(lane); }
  double curve_weight(size_t i, const Eigen::Vector3d&) const { return weights[i]; }
};

struct SharedScratch {
  detail::SharedWindowBuilder builder;
  LaneCurveWeights weights;
};

}  // namespace

std::span<const std::pair<std::string_view, SmoothingVariant>> smoothing_variant_names() {
  static constexpr std::pair<std::string_view, SmoothingVariant> names[] = {
      {"literal", SmoothingVariant::Literal},
      {"robust", SmoothingVariant::Robust},
      {"feature", SmoothingVariant::FeaturePreserving}};
  return names;
}

double flipped_faces_fraction(const Triangles& F, const Positions& before, const Positions& after) {
  int64_t counted = 0, flipped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n0 = (position(before, F(f, 1)) - position(before, F(f, 0)))
                                   .cross(position(before, F(f, 2)) - position(before, F(f, 0)));
    const Eigen::Vector3d n1 = (position(after, F(f, 1)) - position(after, F(f, 0)))
                                   .cross(position(after, F(f, 2)) - position(after, F(f, 0)));
    if (n0.squaredNorm() == 0 || n1.squaredNorm() == 0) continue;
    ++counted;
    flipped += n0.dot(n1) < 0;
  }
  return counted ? static_cast<double>(flipped) / static_cast<double>(counted) : 0.0;
}

SmoothingResult smooth_adaptive(const TriMesh& mesh, const Adjacency& adjacency,
                                const SmoothingOptions& o) {
  double eps = o.scale_absolute;
  if (eps != 0) {
    if (!(eps > 0) || !std::isfinite(eps))
      throw InvalidInput("smoothing: scale_absolute must be a positive finite length");
  } else {
    if (!(o.scale > 0 && o.scale <= 0.5))
      throw InvalidInput("smoothing: scale must be in (0, 0.5] (a fraction of L), got " +
                         std::to_string(o.scale));
    eps = o.scale * bounding_box(mesh).max_side();
  }
  if (o.iterations < 0 || o.iterations > 1000)
    throw InvalidInput("smoothing: iterations must be in [0, 1000]");
  if (!(o.lambda > 0 && o.lambda < 1) || !(o.mu < 0 && o.mu > -1))
    throw InvalidInput("smoothing: lambda must be in (0, 1) and mu in (-1, 0)");
  if (o.threads < 0) throw InvalidInput("smoothing: threads must be >= 0 (0: the process setting)");

  const bool feature = o.variant == SmoothingVariant::FeaturePreserving;
  if (feature && !(o.influence > 0 && o.influence <= 10))
    throw InvalidInput("smoothing: influence must be in (0, 10] (a fraction of eps)");
  const bool curve = o.variant != SmoothingVariant::Literal;
  const double sigma = feature ? o.influence * eps : 0;
  const auto nv = mesh.V.rows();
  std::vector<char> fixed(nv, 0);
  if (o.fix_boundary)
    for (int32_t e = 0; e < adjacency.num_edges(); ++e)
      if (adjacency.edge_face_count[e] == 1)
        fixed[adjacency.edge_vertices[e][0]] = fixed[adjacency.edge_vertices[e][1]] = 1;
  const double r2 = eps * eps;

  Positions current = mesh.V, next(nv, 3);
  for (int pass = 0; pass < 2 * o.iterations; ++pass) {
    const double gamma = pass % 2 == 0 ? o.lambda : o.mu;
    if (!o.shared_windows) {
      detail::parallel_for(
          detail::Threads{o.threads}, nv, [&] { return WindowBuilder(adjacency); },
          [&](int64_t i, WindowBuilder& builder) {
            const auto v = static_cast<int32_t>(i);
            const Eigen::Vector3d p = position(current, v);
            Eigen::Vector3d step = Eigen::Vector3d::Zero();
            if (!fixed[v])
              step = window_step(OneCentreWindow{builder.build(current, v, eps), builder, current,
                                                 mesh.F, adjacency, p, r2},
                                 current, mesh.F, adjacency, p, curve, sigma);
            next.row(v) = (p + gamma * step).transpose();
          },
          64);
    } else {
      // Groups of 32 consecutive vertices (neighbours in the Morton order of
      // compute_roughness) share one traversal; each vertex's step uses the same terms.
      constexpr int64_t kLanes = detail::SharedWindowBuilder::kMaxLanes;
      detail::parallel_for(
          detail::Threads{o.threads}, (nv + kLanes - 1) / kLanes,
          [&] {
            return SharedScratch{detail::SharedWindowBuilder(adjacency), {}};
          },
          [&](int64_t g, SharedScratch& scratch) {
            detail::SharedWindowBuilder& builder = scratch.builder;
            const int64_t begin = g * kLanes, end = std::min(nv, begin + kLanes);
            std::array<int32_t, kLanes> centres{};
            size_t lanes = 0;
            for (int64_t v = begin; v < end; ++v)
              if (!fixed[v]) centres[lanes++] = static_cast<int32_t>(v);
            builder.build(current, std::span<const int32_t>(centres.data(), lanes), eps);
            size_t lane = 0;
            for (int64_t i = begin; i < end; ++i) {
              const auto v = static_cast<int32_t>(i);
              const Eigen::Vector3d p = position(current, v);
              Eigen::Vector3d step = Eigen::Vector3d::Zero();
              if (!fixed[v]) {
                const int l = static_cast<int>(lane++);
                if (curve) scratch.weights.compute(builder, l, current, mesh.F, adjacency, p, r2);
                step = window_step(SharedLaneWindow{builder, l, scratch.weights}, current, mesh.F,
                                   adjacency, p, curve, sigma);
              }
              next.row(v) = (p + gamma * step).transpose();
            }
          },
          2);
    }
    current.swap(next);
    if (o.progress) o.progress(static_cast<double>(pass + 1) / (2 * o.iterations));
  }

  SmoothingResult r;
  r.flipped_faces_fraction = flipped_faces_fraction(mesh.F, mesh.V, current);
  for (Eigen::Index v = 0; v < nv; ++v)
    r.max_displacement = std::max(r.max_displacement, (current.row(v) - mesh.V.row(v)).norm());
  r.V = std::move(current);
  return r;
}

}  // namespace asperity
