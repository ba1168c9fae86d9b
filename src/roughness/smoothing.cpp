#include "asperity/roughness/smoothing.h"

#include <immintrin.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/window.h"
#include "core/huge_pages.h"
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

// For every half-edge k of the adjacency (a -> b = neighbors[k]) and each of the two faces of
// its edge (edge_faces order): the positions of the face's third vertex c in the (sorted)
// neighbour row of a and of b in the row of c. They are what the curve weighting of a crossed
// edge needs to find the crossings of the face's other edges, (a, c) and (c, b), and they do
// not change over the smoothing passes while each half-edge is crossed in some thirty groups,
// so they are found once per smoothing instead of by a search per group. Four bits each (2
// bytes per half-edge, about 12 per vertex, freed with the smoothing: 4 bytes would make the
// smoothing the memory peak); the rare positions beyond them are searched for.
struct FaceFans {
  static constexpr uint16_t kNoFace = 15;  // no face, or a face with a repeated index
  static constexpr uint16_t kSearch = 14;  // a position beyond four bits: searched for instead
  std::vector<uint16_t> of;  // per half-edge, from the low bits: c, b of face 0, c, b of face 1

  FaceFans(const Triangles& F, const Adjacency& adj, detail::Threads threads) {
    detail::resize_advised(of, adj.neighbors.size());
    const int32_t* const nb = adj.neighbors.data();
    // The position of x in the row of v, or kSearch when it does not fit (or is absent).
    auto position = [&](int32_t v, int32_t x) {
      const int32_t* const begin = nb + adj.offsets[v];
      const int32_t* const end = nb + adj.offsets[v + 1];
      const int32_t* const it = begin + detail::SharedWindowBuilder::row_rank(begin, end, x);
      return it != end && *it == x && it - begin < kSearch ? static_cast<uint16_t>(it - begin)
                                                           : kSearch;
    };
    detail::parallel_for(threads, adj.num_vertices(), [&](int64_t v) {
      const auto a = static_cast<int32_t>(v);
      for (int32_t k = adj.offsets[a]; k < adj.offsets[a + 1]; ++k) {
        const int32_t b = nb[k];
        uint16_t fan = 0;
        for (int i = 0; i < 2; ++i) {
          const int32_t f = adj.edge_faces[adj.edge_of[k]][i];
          const int32_t c = f < 0 ? -1 : third_vertex(F, f, a, b);
          const uint16_t jc = c < 0 ? kNoFace : position(a, c);
          const uint16_t jb = c < 0 ? kNoFace : position(c, b);
          fan |= static_cast<uint16_t>((jc | jb << 4) << (8 * i));
        }
        of[k] = fan;
      }
    });
  }
};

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

// The steps of all the windows of a SharedWindowBuilder group, in flat loops over the
// group's crossings and edge points (loops over the few windows of each crossing would end at
// unpredictable counts). What the curve weighting needs of a crossed edge a -> b (its faces,
// their third vertices c, and the crossing edges the curve leaves each face by: (c, b) for the
// windows c belongs to, (a, c) for the others) and the edge's normal in the feature-preserving
// variant are the same for every window that crosses that edge, so they are found once per
// crossing instead of once per edge point. The other crossing point of a face is not
// recomputed but read: it is the window's own edge point on that edge, from the same
// sphere_exit and interpolation of the same coordinates, so the same bits as
// OneCentreWindow's recomputation. Each edge point's weight is the sum of the half segments
// of its faces in their order, and each lane adds its terms in the order of its edge points
// (edge_points(lane)) with window_step's expressions, so every term is the one-centre term.
class GroupSteps {
 public:
  static constexpr int kLanes = detail::SharedWindowBuilder::kMaxLanes;

  // The edge points of the last build of `builder`, in the order of its exits().
  std::span<const Eigen::Vector3d> points(const detail::SharedWindowBuilder& builder,
                                          const Positions& P) {
    const std::span<const detail::SharedCrossing> crossings = builder.crossings();
    const std::span<const double> t = builder.exits();
    const std::span<const int32_t> crossing_of = builder.point_crossings();
    const std::span<const Eigen::Vector3d> formed = builder.point_positions();
    if (formed.size() == t.size()) {  // formed by the builder (the same bits)
      pts_ = formed.data();
      return formed;
    }
    points_.resize(t.size());
    for (size_t p = 0; p < t.size(); ++p) {
      const detail::SharedCrossing& cr = crossings[static_cast<size_t>(crossing_of[p])];
      const Eigen::Vector3d a = position(P, cr.inside);
      points_[p] = a + t[p] * (position(P, cr.outside) - a);
    }
    pts_ = points_.data();
    return points_;
  }

  // The curve weights of those edge points (after points()): OneCentreWindow::curve_weight.
  std::span<const double> curve_weights(const detail::SharedWindowBuilder& builder,
                                        const Positions& P, const Triangles& F,
                                        const Adjacency& adj, const FaceFans& fans, double r2) {
    using detail::SharedCrossing;
    const std::span<const SharedCrossing> crossings = builder.crossings();
    const std::span<const uint8_t> lane_of = builder.point_lanes();
    const std::span<const int32_t> crossing_of = builder.point_crossings();
    const size_t n = lane_of.size();
    links_.resize(2 * crossings.size());
    const bool v3 = detail::window_isa() >= detail::WindowIsa::Avx2;
    if (v3)
      face_links_v3(builder, F, adj, fans, links_.data());
    else
      face_links(builder, F, adj, fans, links_.data());
    // First the other end of each segment (integer work), then the lengths: each loop's
    // iterations are short and independent, so that the square roots overlap.
    others_.resize(2 * n);
    lost_.resize(n);
    const SegmentEnds ends{crossings.data(),
                           lane_of.data(),
                           crossing_of.data(),
                           links_.data(),
                           others_.data(),
                           lost_.data(),
                           n};
    const size_t nlost = v3 ? segment_ends_v3(ends) : segment_ends<false>(ends);
    weights_.resize(n);
    detail::half_segment_sums(pts_, others_.data(), n, weights_.data());
    // The segments whose other end was not found, recomputed as OneCentreWindow does.
    for (size_t i = 0; i < nlost; ++i) {
      const auto p = static_cast<size_t>(lost_[i]);
      const int l = lane_of[p];
      const auto u = static_cast<size_t>(crossing_of[p]);
      const Eigen::Vector3d& x = pts_[p];
      double weight = 0;
      for (size_t k = 0; k < 2; ++k) {
        const Eigen::Vector3d y = exit_crossing(links_[2 * u + k], l) == -1
                                      ? other_end(P, builder, r2, p, k)
                                      : pts_[static_cast<size_t>(others_[2 * p + k])];
        weight += 0.5 * (y - x).norm();
      }
      weights_[p] = weight;
    }
    return weights_;
  }

  // The steps (window_step) of the lanes of the last build of `builder`.
  void compute(const detail::SharedWindowBuilder& builder, const Positions& P, const Triangles& F,
               const Adjacency& adj, const FaceFans* fans, double r2, bool curve, double sigma,
               Eigen::Vector3d* steps) {
    const std::span<const detail::SharedCrossing> crossings = builder.crossings();
    const std::span<const uint8_t> lane_of = builder.point_lanes();
    const std::span<const int32_t> crossing_of = builder.point_crossings();
    const size_t n = lane_of.size();
    points(builder, P);
    if (curve) curve_weights(builder, P, F, adj, *fans, r2);
    const bool feature = sigma > 0;
    if (feature) {
      normals_.resize(crossings.size());
      for (size_t u = 0; u < crossings.size(); ++u) {
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        for (const int32_t f : adj.edge_faces[crossings[u].edge]) {
          if (f < 0) continue;
          const Eigen::Vector3d q0 = position(P, F(f, 0));
          normal += (position(P, F(f, 1)) - q0).cross(position(P, F(f, 2)) - q0);
        }
        const double length = normal.norm();
        normals_[u] = {normal / length, length};
      }
    }

    const int lanes = builder.lanes();
    std::array<Eigen::Vector3d, kLanes> centre, mean, weighted, predicted;
    std::array<double, kLanes> total{}, influence_total{};
    for (int l = 0; l < lanes; ++l) {
      centre[l] = position(P, builder.centre(l));
      mean[l] = weighted[l] = predicted[l] = Eigen::Vector3d::Zero();
    }
    const double inv_2s2 = feature ? 1.0 / (2 * sigma * sigma) : 0;
    // The robust variant (the default) in a loop of its own, on plain arrays: with the
    // variant tests inside, GCC 12 reloads the weights and spills in this loop.
    if (curve && !feature && n > 0) {
      if (detail::window_isa() >= detail::WindowIsa::Avx2)
        robust_sums_v3(lane_of.data(), weights_.data(), pts_->data(), n, lanes, weighted[0].data(),
                       total.data());
      else
        robust_sums(lane_of.data(), weights_.data(), pts_->data(), n, weighted[0].data(),
                    total.data());
    }
    for (size_t p = 0; p < (curve && !feature ? size_t{0} : n); ++p) {
      const int l = lane_of[p];
      const Eigen::Vector3d& x = pts_[p];
      if (!curve) {
        mean[l] += x;
        continue;
      }
      const double weight = weights_[p];
      weighted[l] += weight * x;
      total[l] += weight;
      if (!feature) continue;
      const Normal& normal = normals_[static_cast<size_t>(crossing_of[p])];
      if (!(normal.length > 0)) continue;
      const double d = (x - centre[l]).dot(normal.unit);
      const double w_e = weight * std::exp(-d * d * inv_2s2);
      predicted[l] += w_e * d * normal.unit;
      influence_total[l] += w_e;
    }

    // The curve-weighted steps need the plain mean only in a window whose weights are all 0
    // (never seen on a real mesh): it is summed for those lanes alone, in the same order.
    if (curve && !feature) {
      uint64_t plain = 0;
      for (int l = 0; l < lanes; ++l)
        plain |= static_cast<uint64_t>(builder.edge_point_count(l) != 0 && !(total[l] > 0)) << l;
      if (plain != 0)
        for (size_t p = 0; p < n; ++p)
          if ((plain >> lane_of[p]) & 1u) mean[lane_of[p]] += pts_[p];
    }

    // window_step's conclusion, lane by lane.
    for (int l = 0; l < lanes; ++l) {
      const size_t count = builder.edge_point_count(l);
      if (count == 0)
        steps[l] = Eigen::Vector3d::Zero();
      else if (feature)
        steps[l] = influence_total[l] > 0 ? Eigen::Vector3d(predicted[l] / influence_total[l])
                                          : Eigen::Vector3d::Zero();
      else if (curve && total[l] > 0)
        steps[l] = weighted[l] / total[l] - centre[l];
      else
        steps[l] = mean[l] / static_cast<double>(count) - centre[l];
    }
  }

 private:
  static constexpr int32_t kNoSegment = -2;  // no face, or a face with a repeated index
  // A face of a crossing a -> b with third vertex c: the windows c belongs to, and the
  // crossings (c, b) and (a, c) (-1 when absent).
  struct FaceLink {
    uint64_t with_c;
    int32_t via_c, via_a, c;
  };
  struct Normal {
    Eigen::Vector3d unit;
    double length;
  };
  // The crossing the curve of lane l leaves the face of `link` by, selected without a branch.
  [[gnu::always_inline]] static int32_t exit_crossing(const FaceLink& link, int l) {
    const int32_t via_c = -static_cast<int32_t>((link.with_c >> l) & 1u);
    return (link.via_c & via_c) | (link.via_a & ~via_c);
  }
  // What the loop over the edge points that finds the other ends of their segments reads and
  // writes.
  struct SegmentEnds {
    const detail::SharedCrossing* crossings;
    const uint8_t* lane_of;
    const int32_t* crossing_of;
    const FaceLink* links;
    int32_t* others;
    int32_t* lost;
    size_t n;
  };
  // others[2 p + k] = the index of the edge point the segment of point p in face k ends at,
  // and the list of the points with an end not found; returns their number. The index is
  // point_index, whose bit count is most of this loop's instructions in software (the
  // baseline x86-64 has no POPCNT): `hardware` counts with the instruction, in the copy
  // compiled for it; the same integers either way.
  template <bool hardware>
  [[gnu::always_inline]] static size_t segment_ends(const SegmentEnds& s) {
    size_t nlost = 0;
    for (size_t p = 0; p < s.n; ++p) {
      const int l = s.lane_of[p];
      const auto u = static_cast<size_t>(s.crossing_of[p]);
      const uint64_t below = (uint64_t{1} << l) - 1u;
      bool lost = false;
      for (size_t k = 0; k < 2; ++k) {
        const int32_t other = exit_crossing(s.links[2 * u + k], l);
        // No segment: the point itself, a length 0 that adds nothing to the weight. Not
        // found (never: a neighbour of a member inside a ball is a member of its window):
        // the point too, and the point listed for a recomputation.
        int32_t index = static_cast<int32_t>(p);
        if (other >= 0) {
          const detail::SharedCrossing& cr = s.crossings[other];
          const uint64_t lanes = cr.lanes & below;
          if constexpr (hardware)
            index = cr.first + __builtin_popcountll(lanes);
          else
            index = cr.first + detail::bit_count(lanes);
        }
        s.others[2 * p + k] = index;
        lost |= other == -1;
      }
      s.lost[nlost] = static_cast<int32_t>(p);
      nlost += lost;
    }
    return nlost;
  }
  // The weighted sums of the robust smoothing: acc[3 l + i] += w[p] x[3 p + i] and
  // sum[l] += w[p] for the lane l of each edge point p, in the order of the points.
  [[gnu::always_inline]] static void robust_sums(const uint8_t* lane, const double* w,
                                                 const double* x, size_t n, double* acc,
                                                 double* sum) {
    for (size_t p = 0; p < n; ++p) {
      const size_t l = lane[p];
      const double weight = w[p];
      // weighted[l] += weight * x, by components, as Eigen forms it.
      const double ax = weight * x[3 * p], ay = weight * x[3 * p + 1], az = weight * x[3 * p + 2];
      acc[3 * l] += ax;
      acc[3 * l + 1] += ay;
      acc[3 * l + 2] += az;
      sum[l] += weight;
    }
  }
  // The same sums of lanes [0, lanes) with AVX2: each lane's (x, y, z, weight) in one
  // 4-double accumulator, so that a point is one load, product, sum and store instead of
  // four (the store and reload of an accumulator is the chain of this loop when consecutive
  // points share a lane). The products are weight * (x, y, z, 1): weight * 1 is weight, so
  // every component is the scalar loop's sum of the same terms in the same order.
  ASPERITY_V3 static void robust_sums_v3(const uint8_t* lane, const double* w, const double* x,
                                         size_t n, int lanes, double* acc, double* sum) {
    alignas(32) std::array<double, 4 * kLanes> four;
    for (int l = 0; l < lanes; ++l) {
      four[4 * l] = acc[3 * l];
      four[4 * l + 1] = acc[3 * l + 1];
      four[4 * l + 2] = acc[3 * l + 2];
      four[4 * l + 3] = sum[l];
    }
    const __m256d one = _mm256_setr_pd(0, 0, 0, 1.0);
    const __m256i xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
    for (size_t p = 0; p < n; ++p) {
      // Four doubles from each point (its x y z and the next point's x), the last one masked.
      const __m256d point =
          p + 1 < n ? _mm256_loadu_pd(x + 3 * p) : _mm256_maskload_pd(x + 3 * p, xyz);
      double* const a = four.data() + 4 * static_cast<size_t>(lane[p]);
      const __m256d terms = _mm256_mul_pd(_mm256_set1_pd(w[p]), _mm256_blend_pd(point, one, 8));
      _mm256_store_pd(a, _mm256_add_pd(_mm256_load_pd(a), terms));
    }
    for (int l = 0; l < lanes; ++l) {
      acc[3 * l] = four[4 * l];
      acc[3 * l + 1] = four[4 * l + 1];
      acc[3 * l + 2] = four[4 * l + 2];
      sum[l] = four[4 * l + 3];
    }
  }
  // Selected by the AVX2 and AVX-512 settings of window_isa, which include POPCNT and BMI.
  ASPERITY_V3 static size_t segment_ends_v3(const SegmentEnds& s) { return segment_ends<true>(s); }
  // The two face links of every crossing of the last build of `builder` (integer work).
  [[gnu::always_inline]] static void face_links(const detail::SharedWindowBuilder& builder,
                                                const Triangles& F, const Adjacency& adj,
                                                const FaceFans& fans, FaceLink* links) {
    const std::span<const detail::SharedCrossing> crossings = builder.crossings();
    const int32_t* const nb = adj.neighbors.data();
    for (size_t u = 0; u < crossings.size(); ++u) {
      const detail::SharedCrossing& cr = crossings[u];
      const uint32_t fan = fans.of[static_cast<size_t>(cr.half_edge)];
      for (size_t k = 0; k < 2; ++k) {
        const uint32_t jc = (fan >> (8 * k)) & 15u, jb = (fan >> (8 * k + 4)) & 15u;
        FaceLink& link = links[2 * u + k];
        if (jc == FaceFans::kNoFace) {
          link = {0, kNoSegment, kNoSegment, -1};
        } else if (jc == FaceFans::kSearch || jb == FaceFans::kSearch) {
          const int32_t c = third_vertex(F, adj.edge_faces[cr.edge][k], cr.inside, cr.outside);
          link = {builder.member_mask(c), builder.crossing_index(c, cr.outside),
                  builder.crossing_index(cr.inside, c), c};
        } else {
          const int32_t c = nb[adj.offsets[cr.inside] + jc];
          link = {builder.member_mask(c), builder.crossing_at_position(c, jb),
                  builder.crossing_at(cr.row, jc), c};
        }
      }
    }
  }
  ASPERITY_V3 static void face_links_v3(const detail::SharedWindowBuilder& builder,
                                        const Triangles& F, const Adjacency& adj,
                                        const FaceFans& fans, FaceLink* links) {
    face_links(builder, F, adj, fans, links);
  }
  // The other end of the segment of edge point p in face k, recomputed.
  Eigen::Vector3d other_end(const Positions& P, const detail::SharedWindowBuilder& builder,
                            double r2, size_t p, size_t k) const {
    const int l = builder.point_lanes()[p];
    const auto u = static_cast<size_t>(builder.point_crossings()[p]);
    const detail::SharedCrossing& cr = builder.crossings()[u];
    const FaceLink& link = links_[2 * u + k];
    const Eigen::Vector3d centre = position(P, builder.centre(l));
    return ((link.with_c >> l) & 1u) != 0 ? crossing_point(P, centre, r2, link.c, cr.outside)
                                          : crossing_point(P, centre, r2, cr.inside, link.c);
  }

  std::vector<Eigen::Vector3d> points_;   // the edge points, as exits(), unless the builder's
  const Eigen::Vector3d* pts_ = nullptr;  // the edge points in use: points_ or the builder's
  std::vector<FaceLink> links_;           // two per crossing
  std::vector<Normal> normals_;           // one per crossing (feature-preserving)
  std::vector<int32_t> others_;           // two per edge point: the other end of its segments
  std::vector<double> weights_;           // one per edge point
  std::vector<int32_t> lost_;             // the edge points with a segment end not found
};

struct SharedScratch {
  detail::SharedWindowBuilder builder;
  GroupSteps steps;
};

}  // namespace

void detail::shared_curve_weights(const SharedWindowBuilder& builder, const Positions& P,
                                  const Triangles& F, const Adjacency& adjacency, double r,
                                  std::vector<double>& out) {
  GroupSteps steps;
  steps.points(builder, P);
  const FaceFans fans(F, adjacency, Threads{1});
  const std::span<const double> w = steps.curve_weights(builder, P, F, adjacency, fans, r * r);
  out.assign(w.begin(), w.end());
}

std::span<const std::pair<std::string_view, SmoothingVariant>> smoothing_variant_names() {
  static constexpr std::pair<std::string_view, SmoothingVariant> names[] = {
      {"literal", SmoothingVariant::Literal},
      {"robust", SmoothingVariant::Robust},
      {"feature", SmoothingVariant::FeaturePreserving}};
  return names;
}

double flipped_faces_fraction(const Triangles& F, const Positions& before, const Positions& after,
                              int threads) {
  // On the threads: two integer counts, the same in any order.
  std::atomic<int64_t> counted{0}, flipped{0};
  detail::parallel_ranges(detail::Threads{threads}, F.rows(), [&](int64_t begin, int64_t end) {
    int64_t c = 0, k = 0;
    for (int64_t f = begin; f < end; ++f) {
      const Eigen::Vector3d n0 = (position(before, F(f, 1)) - position(before, F(f, 0)))
                                     .cross(position(before, F(f, 2)) - position(before, F(f, 0)));
      const Eigen::Vector3d n1 = (position(after, F(f, 1)) - position(after, F(f, 0)))
                                     .cross(position(after, F(f, 2)) - position(after, F(f, 0)));
      if (n0.squaredNorm() == 0 || n1.squaredNorm() == 0) continue;
      ++c;
      k += n0.dot(n1) < 0;
    }
    counted.fetch_add(c, std::memory_order_relaxed);
    flipped.fetch_add(k, std::memory_order_relaxed);
  });
  return counted ? static_cast<double>(flipped) / static_cast<double>(counted) : 0.0;
}

void validate_passes(const SmoothingOptions& o, const char* what) {
  const std::string where = what;
  if (o.iterations < 0 || o.iterations > 1000)
    throw InvalidInput(where + ": iterations must be in [0, 1000], got " +
                       std::to_string(o.iterations));
  if (!(o.lambda > 0 && o.lambda < 1) || !(o.mu < 0 && o.mu > -1))
    throw InvalidInput(where + ": lambda must be in (0, 1) and mu in (-1, 0)");
  bool known = false;
  for (const auto& [name, v] : smoothing_variant_names()) known |= v == o.variant;
  if (!known) throw InvalidInput(where + ": unknown smoothing variant");
  if (o.variant == SmoothingVariant::FeaturePreserving && !(o.influence > 0 && o.influence <= 10))
    throw InvalidInput(where + ": influence must be in (0, 10] (a fraction of eps), got " +
                       detail::format_number(o.influence));
  validate_threads(o.threads, what);
}

void validate(const SmoothingOptions& o) {
  if (o.scale_absolute != 0) {
    if (!(o.scale_absolute > 0) || !std::isfinite(o.scale_absolute))
      throw InvalidInput("smoothing: scale_absolute must be a positive finite length");
  } else if (!(o.scale > 0 && o.scale <= 0.5)) {
    throw InvalidInput("smoothing: scale must be in (0, 0.5] (a fraction of L), got " +
                       detail::format_number(o.scale));
  }
  validate_passes(o, "smoothing");
}

SmoothingResult smooth_adaptive(const TriMesh& mesh, const Adjacency& adjacency,
                                const SmoothingOptions& o) {
  return detail::smooth_groups(mesh, adjacency, o, {});
}

SmoothingResult detail::smooth_groups(const TriMesh& mesh, const Adjacency& adjacency,
                                      const SmoothingOptions& o, std::span<const uint8_t> depth) {
  validate(o);
  const double eps =
      o.scale_absolute != 0 ? o.scale_absolute : o.scale * bounding_box(mesh).max_side();
  const bool feature = o.variant == SmoothingVariant::FeaturePreserving;
  const bool curve = o.variant != SmoothingVariant::Literal;
  const double sigma = feature ? o.influence * eps : 0;
  const auto nv = mesh.V.rows();
  std::vector<char> fixed(nv, 0);
  if (o.fix_boundary)
    for (int32_t e = 0; e < adjacency.num_edges(); ++e)
      if (adjacency.edge_face_count[e] == 1)
        fixed[adjacency.edge_vertices[e][0]] = fixed[adjacency.edge_vertices[e][1]] = 1;
  const double r2 = eps * eps;

  // Uninitialised, advised, then filled: the advice must come before the first touch.
  Positions current(nv, 3), next(nv, 3);
  detail::advise_huge_pages(current.data(), static_cast<size_t>(current.size()) * sizeof(double));
  detail::advise_huge_pages(next.data(), static_cast<size_t>(next.size()) * sizeof(double));
  current = mesh.V;
  std::optional<FaceFans> fans;  // built by the first shared curve-weighted pass
  for (int pass = 0; pass < 2 * o.iterations; ++pass) {
    const double gamma = pass % 2 == 0 ? o.lambda : o.mu;
    constexpr int64_t kLanes = detail::SharedWindowBuilder::kMaxLanes;
    const detail::GroupMask mask{depth, 2 * o.iterations + 1 - pass};
    if (!o.shared_windows) {
      detail::parallel_for(
          detail::Threads{o.threads}, nv, [&] { return WindowBuilder(adjacency); },
          [&](int64_t i, WindowBuilder& builder) {
            const auto v = static_cast<int32_t>(i);
            const Eigen::Vector3d p = position(current, v);
            Eigen::Vector3d step = Eigen::Vector3d::Zero();
            if (!fixed[v] && mask.computes(v / kLanes))
              step = window_step(OneCentreWindow{builder.build(current, v, eps), builder, current,
                                                 mesh.F, adjacency, p, r2},
                                 current, mesh.F, adjacency, p, curve, sigma);
            next.row(v) = (p + gamma * step).transpose();
          },
          64);
    } else {
      // Groups of 64 consecutive vertices (neighbours in the Morton order of
      // compute_roughness) share one traversal; each vertex's step uses the same terms.
      if (curve && !fans) fans.emplace(mesh.F, adjacency, detail::Threads{o.threads});
      detail::parallel_for(
          detail::Threads{o.threads}, (nv + kLanes - 1) / kLanes,
          [&] {
            return SharedScratch{detail::SharedWindowBuilder(adjacency), {}};
          },
          [&](int64_t g, SharedScratch& scratch) {
            detail::SharedWindowBuilder& builder = scratch.builder;
            const int64_t begin = g * kLanes, end = std::min(nv, begin + kLanes);
            if (!mask.computes(g)) {
              next.middleRows(begin, end - begin) = current.middleRows(begin, end - begin);
              return;
            }
            std::array<int32_t, kLanes> centres{};
            size_t lanes = 0;
            for (int64_t v = begin; v < end; ++v)
              if (!fixed[v]) centres[lanes++] = static_cast<int32_t>(v);
            builder.build(current, std::span<const int32_t>(centres.data(), lanes), eps, false,
                          true);
            std::array<Eigen::Vector3d, kLanes> steps;
            scratch.steps.compute(builder, current, mesh.F, adjacency, fans ? &*fans : nullptr, r2,
                                  curve, sigma, steps.data());
            size_t lane = 0;
            for (int64_t i = begin; i < end; ++i) {
              const auto v = static_cast<int32_t>(i);
              const Eigen::Vector3d p = position(current, v);
              const Eigen::Vector3d step = fixed[v] ? Eigen::Vector3d::Zero() : steps[lane++];
              next.row(v) = (p + gamma * step).transpose();
            }
          },
          2);
    }
    current.swap(next);
    if (o.progress) o.progress(static_cast<double>(pass + 1) / (2 * o.iterations));
  }

  SmoothingResult r;
  r.flipped_faces_fraction = flipped_faces_fraction(mesh.F, mesh.V, current, o.threads);
  {  // On the threads: a maximum of lengths (never -0; std::max(m, NaN) keeps m), so the same
     // whichever piece is folded in first.
    std::mutex folding;
    detail::parallel_ranges(detail::Threads{o.threads}, nv, [&](int64_t begin, int64_t end) {
      double m = 0;
      for (int64_t v = begin; v < end; ++v)
        m = std::max(m, (current.row(v) - mesh.V.row(v)).norm());
      const std::lock_guard lock(folding);
      r.max_displacement = std::max(r.max_displacement, m);
    });
  }
  r.V = std::move(current);
  return r;
}

}  // namespace asperity
