#include "asperity/roughness/curvature.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/threads.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/option_fields.h"
#include "asperity/roughness/window.h"
#include "core/huge_pages.h"
#include "core/parallel.h"
#include "core/spatial_order.h"
#include "roughness/curvature_order.h"
#include "roughness/shared_window.h"

namespace asperity {
namespace {

// Below this shape quality q = |n| / l^2 (twice the area over the longest side squared; 0.87
// for an equilateral face) a face's normal is blended towards the normal of its vertices.
// The normal of a face of quality q turns by about d / (q l) when its corners move by d, so
// the normal of a sliver or a needle is set by rounding noise, and the signed dihedral angles
// of its edges, each in (-pi, pi], then wrap around at random (docs/algorithms.md §2,
// "Slivers").
constexpr double kSliverQuality = 1e-2;

Eigen::Vector3d vertex_normal(const Positions& P, const Triangles& F, const Adjacency& adj,
                              int32_t v, std::vector<int32_t>& scratch);

// The quality test of unit_face_normal: whether face f (three distinct, finite corners) is
// below kSliverQuality, so that its normal reads the normals of its vertices.
bool is_sliver(const Positions& P, const Triangles& F, int32_t f) {
  const int32_t i = F(f, 0), j = F(f, 1), k = F(f, 2);
  if (i == j || j == k || k == i) return false;
  const Eigen::Vector3d a = position(P, i), b = position(P, j), c = position(P, k);
  const double len = (b - a).cross(c - b).norm();
  if (!std::isfinite(len)) return false;
  const double l2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return l2 > 0 && !(len >= kSliverQuality * l2 && len > 0);
}

// The vertex normals that sliver faces read, each computed once: vertex_normal costs the
// vertex's valence, and the faces around a vertex of high valence are often all slivers (a
// fan of n faces would cost n^2 if each face summed its centre's n faces again).
struct SliverVertexNormals {
  std::vector<int32_t> vertices;         // sorted
  std::vector<Eigen::Vector3d> normals;  // parallel to vertices
  SliverVertexNormals(const Positions& P, const Triangles& F, const Adjacency& adj,
                      detail::Threads threads) {
    // The corners of the slivers, listed on the threads (a scan of every face, where real
    // meshes have a few slivers: 42 of the Lion's 77K faces); the order in which the pieces
    // add theirs does not matter, as the list is then sorted and deduplicated.
    std::mutex listing;
    detail::parallel_ranges(threads, F.rows(), [&](int64_t begin, int64_t end) {
      std::vector<int32_t> corners;
      for (int64_t f = begin; f < end; ++f)
        if (is_sliver(P, F, static_cast<int32_t>(f)))
          for (int c = 0; c < 3; ++c) corners.push_back(F(f, c));
      const std::lock_guard lock(listing);
      vertices.insert(vertices.end(), corners.begin(), corners.end());
    });
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    normals.resize(vertices.size());
    detail::parallel_for(
        threads, static_cast<int64_t>(vertices.size()), [] { return std::vector<int32_t>(); },
        [&](int64_t k, std::vector<int32_t>& scratch) {
          normals[k] = vertex_normal(P, F, adj, vertices[k], scratch);
        });
  }
  const Eigen::Vector3d& of(int32_t v) const {
    return normals[std::lower_bound(vertices.begin(), vertices.end(), v) - vertices.begin()];
  }
};

// The unit normal of face f used for the dihedral angles (zero where it is undefined). A face
// of quality q >= kSliverQuality keeps its own normal n / |n|, bit for bit. Below, the normal
// is n / (kSliverQuality l^2) + (1 - q / kSliverQuality) m, normalised, with m the unit sum
// of its three vertex normals: continuous in the positions (it is n / |n| at the threshold
// and m at q = 0), and set by the well-shaped faces around a sliver rather than by the
// sliver's rounding noise. A face that repeats an index has no normal, as before.
Eigen::Vector3d unit_face_normal(const Positions& P, const Triangles& F,
                                 const SliverVertexNormals& vertex_normals, int32_t f) {
  const int32_t i = F(f, 0), j = F(f, 1), k = F(f, 2);
  if (i == j || j == k || k == i) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d a = position(P, i), b = position(P, j), c = position(P, k);
  const Eigen::Vector3d n = (b - a).cross(c - b);
  const double len = n.norm();
  if (!std::isfinite(len)) return Eigen::Vector3d::Zero();
  const double l2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  if (!(l2 > 0)) return Eigen::Vector3d::Zero();  // three coincident corners: no normal at all
  if (len >= kSliverQuality * l2 && len > 0) return n / len;
  Eigen::Vector3d m = vertex_normals.of(i) + vertex_normals.of(j) + vertex_normals.of(k);
  const double mlen = m.norm();
  if (!(mlen > 0) || !std::isfinite(mlen))
    return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d blend =
      n / (kSliverQuality * l2) + (1 - len / (kSliverQuality * l2)) * (m / mlen);
  const double blen = blend.norm();
  return blen > 0 ? Eigen::Vector3d(blend / blen) : Eigen::Vector3d::Zero();
}

// beta(e) / |e| for every edge, so that an edge contributes coef * frac * d dᵀ where d is the
// edge vector and frac the fraction of it inside the ball: beta |e ∩ B| ê êᵀ. The two face
// normals are recomputed per edge rather than stored (48 bytes per vertex less at the
// roughness pipeline's memory peak; the same arithmetic, so the same bits).
std::vector<double> dihedral_coefficients(const Positions& P, const Triangles& F,
                                          const Adjacency& adj, detail::Threads threads) {
  std::vector<double> coef;
  detail::resize_advised(coef, static_cast<size_t>(adj.num_edges()), 0.0);
  const SliverVertexNormals vertex_normals(P, F, adj, threads);
  detail::parallel_for(threads, adj.num_edges(), [&](int64_t e) {
    if (adj.edge_face_count[e] != 2) return;  // boundary or non-manifold: no dihedral angle
    const auto [a, b] = adj.edge_vertices[e];
    const auto [f1, f2] = adj.edge_faces[e];
    const Eigen::Vector3d n1 = unit_face_normal(P, F, vertex_normals, f1);
    const Eigen::Vector3d n2 = unit_face_normal(P, F, vertex_normals, f2);
    if (n1.isZero() || n2.isZero()) return;
    Eigen::Vector3d d = position(P, b) - position(P, a);
    const double len = d.norm();
    if (!(len > 0)) return;
    // Orient ê along the edge as it runs in f1's counter-clockwise order, so the sign of
    // beta is the same for every convex edge whichever face is listed first.
    const bool forward = (F(f1, 0) == a && F(f1, 1) == b) || (F(f1, 1) == a && F(f1, 2) == b) ||
                         (F(f1, 2) == a && F(f1, 0) == b);
    if (!forward) d = -d;
    const double beta = std::atan2(n1.cross(n2).dot(d / len), n1.dot(n2));
    coef[e] = beta / len;
  });
  return coef;
}

// Sum of the area normals of the faces around v, in increasing face order (the order of
// Adjacency::faces_of), computed where it is needed rather than stored for every vertex. A
// face listing v twice has a zero area normal, so listing it once changes nothing. Without
// the vertex -> face table the faces are those of v's edges, sorted and deduplicated in
// `scratch`: the same faces in the same order, hence the same bits, when no edge has more
// than two faces (edge_faces keeps two; compute_roughness keeps the table otherwise).
Eigen::Vector3d vertex_normal(const Positions& P, const Triangles& F, const Adjacency& adj,
                              int32_t v, std::vector<int32_t>& scratch) {
  std::span<const int32_t> faces;
  if (adj.has_vertex_faces()) {
    faces = adj.faces_of(v);
  } else {
    scratch.clear();
    for (const int32_t e : adj.edges_of(v))
      for (const int32_t f : adj.edge_faces[e])
        if (f >= 0) scratch.push_back(f);
    std::sort(scratch.begin(), scratch.end());
    scratch.erase(std::unique(scratch.begin(), scratch.end()), scratch.end());
    faces = scratch;
  }
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (const int32_t f : faces) {
    const Eigen::Vector3d a = position(P, F(f, 0)), b = position(P, F(f, 1)),
                          c = position(P, F(f, 2));
    const Eigen::Vector3d area_normal = (b - a).cross(c - a);
    if (area_normal.allFinite()) n += area_normal;
  }
  return n;
}

// The state of one thread of compute_curvature.
struct CurvatureScratch {
  explicit CurvatureScratch(const Adjacency& adjacency) : builder(adjacency) {}
  detail::SharedWindowBuilder builder;
  std::vector<std::array<double, 6>> crossing_half;  // per crossing: the half tensor of its edge
  std::vector<int32_t> faces;  // vertex_normal without the vertex -> face table
};

// t += w d dᵀ (its 6 distinct entries), d = b - a.
inline void add_edge_tensor(const double* a, const double* b, double w, double* t) {
  const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
  t[0] += w * dx * dx;
  t[1] += w * dx * dy;
  t[2] += w * dx * dz;
  t[3] += w * dy * dy;
  t[4] += w * dy * dz;
  t[5] += w * dz * dz;
}

}  // namespace

void validate(const CurvatureOptions& options) {
  // The ranges and names of the field table (roughness/option_fields.cpp, what --help
  // prints); the radius only when no absolute radius overrides it.
  for (const Field<CurvatureOptions>& f : fields_of<CurvatureOptions>())
    if (f.name != "radius" || options.radius_absolute == 0) f.check(options, "curvature");
  validate_threads(options.threads, "curvature");
}

namespace {
// curvature_radius with the box's largest side given (0: computed here).
double radius_of(const TriMesh& mesh, const Adjacency& adjacency, const CurvatureOptions& options,
                 double max_side) {
  validate(options);
  if (options.radius_absolute != 0) return options.radius_absolute;
  const double rho = options.radius * (max_side > 0 ? max_side : bounding_box(mesh).max_side());
  if (options.rule == RadiusRule::Fixed) return rho;
  return std::max(rho, mean_edge_length(mesh.V, adjacency));
}
}  // namespace

double curvature_radius(const TriMesh& mesh, const Adjacency& adjacency,
                        const CurvatureOptions& options) {
  return radius_of(mesh, adjacency, options, 0);
}

Curvature compute_curvature(const TriMesh& mesh, const Adjacency& adjacency,
                            const CurvatureOptions& options) {
  validate(options);
  // Windows are shared by 64 consecutive vertices of a spatial order, so that they overlap
  // whatever the input order.
  const std::vector<int32_t> order = detail::spatial_order(mesh.V, bounding_box(mesh));
  return detail::compute_curvature_in_order(mesh, adjacency, options, order);
}

Curvature compute_curvature(const PreparedMesh& p, const CurvatureOptions& options) {
  validate(options);
  // p.order is the spatial order of p.report.bbox, the box compute_curvature computes.
  return detail::compute_curvature_in_order(p.mesh, input_order_adjacency(p), options, p.order,
                                            p.L());
}

Curvature detail::compute_curvature_in_order(const TriMesh& mesh, const Adjacency& adjacency,
                                             const CurvatureOptions& options,
                                             std::span<const int32_t> order, double max_side,
                                             GroupMask mask) {
  validate(options);
  {
    // The tensor sums squared lengths, which overflow beyond about 1e154 and lose precision
    // below 1e-154: far from L = 1 the mesh is scaled by a power of two 2^-e (exact, so the
    // result is that of the unscaled computation wherever that one is representable) and the
    // curvatures and radius scaled back.
    int e = 0;
    std::frexp(max_side > 0 ? max_side : bounding_box(mesh).max_side(), &e);
    if (e > 256 || e < -256) {
      TriMesh scaled;
      scaled.V = mesh.V * std::ldexp(1.0, -e);
      scaled.F = mesh.F;
      CurvatureOptions o = options;
      o.radius_absolute = std::ldexp(o.radius_absolute, -e);
      Curvature c = compute_curvature_in_order(scaled, adjacency, o, order, 0, mask);
      c.k_max *= std::ldexp(1.0, -e);
      c.k_min *= std::ldexp(1.0, -e);
      c.radius = std::ldexp(c.radius, e);
      return c;
    }
  }
  const double rho = radius_of(mesh, adjacency, options, max_side);
  const Positions& P = mesh.V;
  const auto nv = P.rows();
  const detail::Threads threads{options.threads};
  const std::vector<double> coef = dihedral_coefficients(P, mesh.F, adjacency, threads);
  const double inv_area = 1.0 / (std::numbers::pi * rho * rho);

  Curvature out;
  out.radius = rho;
  out.k_max.resize(nv);  // read at random by the windows' means (kav)
  detail::advise_huge_pages(out.k_max.data(), static_cast<size_t>(nv) * sizeof(double));
  if (options.k_min) out.k_min.resize(nv);
  if (options.directions) {
    out.dir_max.setZero(nv, 3);
    out.dir_min.setZero(nv, 3);
  }
  // The windows of 64 consecutive vertices of a spatial order share one traversal
  // (SharedWindowBuilder). Each window's tensor is the sum over its members a of the half
  // tensor H(a) = sum over the edges (a, b) of 0.5 beta/|e| d dᵀ: an edge with both ends in
  // the window gets its two halves, and an edge crossed by the sphere at t gets its half from
  // a plus (2t - 1) times that half, so that it counts t beta/|e| d dᵀ as in the definition.
  // H(a) does not depend on the window, so it is formed once per member of the union and
  // added to each of its windows: no per-window work per edge. The same terms as one window
  // at a time, summed in another order (docs/algorithms.md §3).
  // The centre of lane l of group g: order[64 g + l], or 64 g + l without an order.
  auto centres = [&](int64_t begin, int64_t n, std::array<int32_t, 64>& lane_centres) {
    for (int64_t l = 0; l < n; ++l)
      lane_centres[static_cast<size_t>(l)] =
          order.empty() ? static_cast<int32_t>(begin + l) : order[static_cast<size_t>(begin + l)];
    return std::span<const int32_t>(lane_centres.data(), static_cast<size_t>(n));
  };
  constexpr int64_t kLanes = detail::SharedWindowBuilder::kMaxLanes;
  const double* const pos = P.data();
  const int32_t* const offsets = adjacency.offsets.data();
  const int32_t* const neighbors = adjacency.neighbors.data();
  const int32_t* const edge_of = adjacency.edge_of.data();
  detail::parallel_for(
      threads, (nv + kLanes - 1) / kLanes, [&] { return CurvatureScratch(adjacency); },
      [&](int64_t g, CurvatureScratch& scratch) {
        detail::SharedWindowBuilder& builder = scratch.builder;
        const int64_t begin = g * kLanes, lanes = std::min<int64_t>(kLanes, nv - begin);
        std::array<int32_t, kLanes> lane_centres{};
        if (!mask.computes(g)) {
          for (const int32_t v : centres(begin, lanes, lane_centres)) {
            out.k_max[v] = 0;
            if (options.k_min) out.k_min[v] = 0;
          }
          return;  // the directions are zero already
        }
        builder.build(P, centres(begin, lanes, lane_centres), rho, false);
        alignas(32) std::array<std::array<double, 6>, kLanes> t{};
        builder.for_each_member([&](int32_t a, uint64_t windows) {
          double h[6] = {0, 0, 0, 0, 0, 0};
          const double* const pa = pos + 3 * static_cast<size_t>(a);
          for (int32_t k = offsets[a]; k < offsets[a + 1]; ++k) {
            const double c = coef[static_cast<size_t>(edge_of[k])];
            if (c != 0)
              add_edge_tensor(pa, pos + 3 * static_cast<size_t>(neighbors[k]), 0.5 * c, h);
          }
          for (uint64_t m = windows; m != 0; m &= m - 1) {
            double* const tl = t[static_cast<size_t>(__builtin_ctzll(m))].data();
            for (int j = 0; j < 6; ++j) tl[j] += h[j];
          }
        });
        const std::span<const detail::SharedCrossing> crossings = builder.crossings();
        scratch.crossing_half.resize(crossings.size());
        for (size_t u = 0; u < crossings.size(); ++u) {
          std::array<double, 6>& h = scratch.crossing_half[u];
          h.fill(0);
          const double c = coef[static_cast<size_t>(crossings[u].edge)];
          add_edge_tensor(pos + 3 * static_cast<size_t>(crossings[u].inside),
                          pos + 3 * static_cast<size_t>(crossings[u].outside), 0.5 * c, h.data());
        }
        const std::span<const double> exits = builder.exits();
        const std::span<const uint8_t> lane_of = builder.point_lanes();
        const std::span<const int32_t> crossing_of = builder.point_crossings();
        for (size_t p = 0; p < exits.size(); ++p) {
          const double s = 2 * exits[p] - 1;
          const std::array<double, 6>& h =
              scratch.crossing_half[static_cast<size_t>(crossing_of[p])];
          double* const tl = t[lane_of[p]].data();
          for (int j = 0; j < 6; ++j) tl[j] += s * h[j];
        }
        for (int l = 0; l < static_cast<int>(lanes); ++l) {
          const int32_t v = builder.centre(l);
          const double* const tl = t[static_cast<size_t>(l)].data();
          Eigen::Matrix3d T;
          T << tl[0], tl[1], tl[2], tl[1], tl[3], tl[4], tl[2], tl[4], tl[5];
          T *= inv_area;
          double kmax = 0, kmin = 0;
          Eigen::Vector3d dmax = Eigen::Vector3d::Zero(), dmin = Eigen::Vector3d::Zero();
          if (!T.isZero(0)) {
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(T);
            const Eigen::Vector3d lambda = solver.eigenvalues();
            const Eigen::Matrix3d& vec = solver.eigenvectors();
            // The normal direction: the eigenvector closest to the vertex normal (falls back
            // to the eigenvalue of least magnitude where the normal is undefined).
            int normal_index = 0;
            const Eigen::Vector3d n = vertex_normal(P, mesh.F, adjacency, v, scratch.faces);
            if (n.squaredNorm() > 0) {
              const Eigen::Vector3d align = (vec.transpose() * n).cwiseAbs();
              align.maxCoeff(&normal_index);
            } else {
              lambda.cwiseAbs().minCoeff(&normal_index);
            }
            int big = (normal_index + 1) % 3, small = (normal_index + 2) % 3;
            if (std::abs(lambda[small]) > std::abs(lambda[big])) std::swap(big, small);
            kmax = std::abs(lambda[big]);
            kmin = lambda[big] >= 0 ? lambda[small] : -lambda[small];
            dmin = vec.col(big);    // swapped: the largest eigenvalue's vector is the
            dmax = vec.col(small);  // direction of minimum curvature
          }
          out.k_max[v] = kmax;
          if (options.k_min) out.k_min[v] = kmin;
          if (options.directions) {
            out.dir_max.row(v) = dmax.transpose();
            out.dir_min.row(v) = dmin.transpose();
          }
        }
      },
      2);
  return out;
}

}  // namespace asperity
