#include "asperity/metrics/estimators.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "asperity/core/visit_stamp.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"

namespace asperity {
namespace {

constexpr std::array<std::pair<RoughnessMethod, std::string_view>, 6> kNames = {{
    {RoughnessMethod::Lavoue2009, "lavoue2009"},
    {RoughnessMethod::GeometricLaplacian, "gl"},
    {RoughnessMethod::M1, "m1"},
    {RoughnessMethod::M2, "m2"},
    {RoughnessMethod::CurvatureVariance, "curvature-variance"},
    {RoughnessMethod::Fmpd, "fmpd"},
}};

using Vec3 = Eigen::Vector3d;

bool proper(const Triangles& F, Eigen::Index f) {
  return F(f, 0) != F(f, 1) && F(f, 1) != F(f, 2) && F(f, 0) != F(f, 2);
}

// Edge id joining a and b, or -1.
int32_t find_edge(const Adjacency& adj, int32_t a, int32_t b) {
  const auto nb = adj.neighbors_of(a);
  const auto it = std::lower_bound(nb.begin(), nb.end(), b);
  if (it == nb.end() || *it != b) return -1;
  return adj.edges_of(a)[static_cast<size_t>(it - nb.begin())];
}

// Unit face normals; zero for a face with a repeated index or zero area.
Positions face_normals(const TriMesh& m) {
  Positions N = Positions::Zero(m.F.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    if (!proper(m.F, f)) continue;
    const Vec3 a = position(m.V, m.F(f, 0));
    const Vec3 n = (position(m.V, m.F(f, 1)) - a).cross(position(m.V, m.F(f, 2)) - a);
    const double len = n.norm();
    if (len > 0 && std::isfinite(len)) N.row(f) = (n / len).transpose();
  }
  return N;
}

// Population mean and variance, two passes (no cancellation); 0 for an empty set.
double variance(std::span<const double> x) {
  if (x.empty()) return 0.0;
  double mean = 0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double var = 0;
  for (const double v : x) var += (v - mean) * (v - mean);
  return var / static_cast<double>(x.size());
}

// ---- §6.1 Karni-Gotsman geometric Laplacian -------------------------------------------------

Eigen::VectorXd geometric_laplacian(const TriMesh& m, const Adjacency& adj) {
  Eigen::VectorXd out(m.V.rows());
  detail::parallel_for(m.V.rows(), [&](int64_t i) {
    const auto v = static_cast<int32_t>(i);
    const Vec3 p = position(m.V, v);
    Vec3 sum = Vec3::Zero();  // sum of (p_i - p) / l_i: p - centroid without cancellation
    double weight = 0;
    for (const int32_t n : adj.neighbors_of(v)) {
      const Vec3 d = position(m.V, n) - p;
      const double l = d.norm();
      if (!(l > std::numeric_limits<double>::epsilon())) continue;  // MEPP's zero-distance skip
      sum += d / l;
      weight += 1 / l;
    }
    out[v] = weight > 0 ? (sum / weight).norm() : 0.0;
  });
  return out;
}

// ---- §6.2 Corsini M1: dihedral-angle variance ----------------------------------------------

Eigen::VectorXd dihedral_variance(const TriMesh& m, const Adjacency& adj, DihedralStar star) {
  const Positions N = face_normals(m);
  // phi(e) in [0, pi] for interior manifold edges of non-zero length between two faces with
  // a normal; -1 marks the excluded edges.
  std::vector<double> phi(static_cast<size_t>(adj.num_edges()), -1.0);
  detail::parallel_for(adj.num_edges(), [&](int64_t e) {
    if (adj.edge_face_count[e] != 2) return;
    const auto [a, b] = adj.edge_vertices[e];
    if (!((position(m.V, a) - position(m.V, b)).norm() > 0)) return;
    const auto [f, g] = adj.edge_faces[e];
    const Vec3 nf = N.row(f).transpose(), ng = N.row(g).transpose();
    if (nf.squaredNorm() == 0 || ng.squaredNorm() == 0) return;
    phi[e] = std::acos(std::clamp(nf.dot(ng), -1.0, 1.0));
  });
  Eigen::VectorXd out(m.V.rows());
  struct Scratch {
    std::vector<int32_t> edges;
    std::vector<double> angles;
  };
  detail::parallel_for(
      m.V.rows(), [] { return Scratch{}; },
      [&](int64_t i, Scratch& s) {
        const auto v = static_cast<int32_t>(i);
        s.edges.assign(adj.edges_of(v).begin(), adj.edges_of(v).end());
        if (star == DihedralStar::Closed) {
          for (const int32_t f : adj.faces_of(v)) {
            if (!proper(m.F, f)) continue;
            int32_t others[2], k = 0;
            for (int c = 0; c < 3; ++c)
              if (m.F(f, c) != v) others[k++] = m.F(f, c);
            const int32_t e = find_edge(adj, others[0], others[1]);
            if (e >= 0) s.edges.push_back(e);
          }
          // Duplicate faces would list an opposite edge twice: count each edge once.
          std::sort(s.edges.begin(), s.edges.end());
          s.edges.erase(std::unique(s.edges.begin(), s.edges.end()), s.edges.end());
        }
        s.angles.clear();
        for (const int32_t e : s.edges)
          if (phi[e] >= 0) s.angles.push_back(phi[e]);
        out[v] = s.angles.size() < 2 ? 0.0 : variance(s.angles);
      },
      256);
  return out;
}

// ---- §6.3 Corsini M2: multi-scale variance of the distance to a Taubin-smoothed mesh -------

Eigen::VectorXd distance_variance(const TriMesh& m, const Adjacency& adj,
                                  const EstimatorOptions& o) {
  const Eigen::Index n = m.V.rows();
  Positions smooth = m.V, scratch(n, 3);
  Eigen::VectorXd total = Eigen::VectorXd::Zero(n), d(n);
  struct Ring {
    VisitStamp seen;
    std::vector<int32_t> queue;
  };
  for (int s = 1; s <= o.m2_scales; ++s) {
    // Scale s has 5 s (lambda, mu) iterations in all: continue from scale s - 1.
    for (int it = 0; it < 5; ++it) {
      umbrella_step(adj, smooth, scratch, o.m2_lambda);
      umbrella_step(adj, scratch, smooth, o.m2_mu);
    }
    // d_s(v) = (p - p_s) . n_s, n_s the area-weighted normal of the smoothed mesh.
    detail::parallel_for(n, [&](int64_t i) {
      const auto v = static_cast<int32_t>(i);
      Vec3 normal = Vec3::Zero();
      for (const int32_t f : adj.faces_of(v)) {
        const Vec3 a = position(smooth, m.F(f, 0));
        normal += (position(smooth, m.F(f, 1)) - a).cross(position(smooth, m.F(f, 2)) - a);
      }
      const double len = normal.norm();
      d[v] = len > 0 ? (position(m.V, v) - position(smooth, v)).dot(normal / len) : 0.0;
    });
    // Variance of d_s over the s-ring of v (v included), by breadth-first search to depth s.
    detail::parallel_for(
        n,
        [&] {
          return Ring{VisitStamp(static_cast<size_t>(n)), {}};
        },
        [&](int64_t i, Ring& r) {
          const auto v = static_cast<int32_t>(i);
          r.seen.begin();
          r.queue.assign(1, v);
          r.seen.mark(v);
          size_t begin = 0;
          for (int depth = 0; depth < s; ++depth) {
            const size_t end = r.queue.size();
            for (size_t q = begin; q < end; ++q)
              for (const int32_t nb : adj.neighbors_of(r.queue[q]))
                if (r.seen.visit(nb)) r.queue.push_back(nb);
            begin = end;
          }
          double mean = 0;
          for (const int32_t u : r.queue) mean += d[u];
          mean /= static_cast<double>(r.queue.size());
          double var = 0;
          for (const int32_t u : r.queue) var += (d[u] - mean) * (d[u] - mean);
          total[v] += var / static_cast<double>(r.queue.size());
        },
        64);
  }
  return total / static_cast<double>(o.m2_scales);
}

// ---- §6.4 Lavoué 2006 curvature variance (the MSDM sigma) ----------------------------------

Eigen::VectorXd curvature_variance(const TriMesh& m, const Adjacency& adj,
                                   const EstimatorOptions& o) {
  CurvatureOptions copt = o.cv_curvature;
  copt.directions = false;
  const Curvature k = compute_curvature(m, adj, copt);
  const Eigen::VectorXd c = 0.5 * (k.k_max.cwiseAbs() + k.k_min.cwiseAbs());
  const double inv_two_sigma2 = 1 / (2 * o.cv_sigma * o.cv_sigma);
  Eigen::VectorXd out(m.V.rows());
  struct Scratch {
    WindowBuilder builder;
    std::vector<double> value, weight;
  };
  detail::parallel_for(
      m.V.rows(),
      [&] {
        return Scratch{WindowBuilder(adj), {}, {}};
      },
      [&](int64_t i, Scratch& s) {
        const auto v = static_cast<int32_t>(i);
        const Window& w = s.builder.build(m.V, v, o.cv_window);
        const Vec3 centre = position(m.V, v);
        s.value.clear();
        s.weight.clear();
        // MSDM2-style samples (spec §3.2): centre, each member once, each edge point.
        for (const int32_t u : w.vertices) {
          s.value.push_back(c[u]);
          s.weight.push_back(std::exp(-(position(m.V, u) - centre).squaredNorm() * inv_two_sigma2));
        }
        for (const EdgePoint& e : w.edge_points) {
          const Vec3 p =
              position(m.V, e.inside) + e.t * (position(m.V, e.outside) - position(m.V, e.inside));
          s.value.push_back((1 - e.t) * c[e.inside] + e.t * c[e.outside]);
          s.weight.push_back(std::exp(-(p - centre).squaredNorm() * inv_two_sigma2));
        }
        double sw = 0, mu = 0;
        for (size_t j = 0; j < s.value.size(); ++j) {
          sw += s.weight[j];
          mu += s.weight[j] * s.value[j];
        }
        if (!(sw > 0)) {
          out[v] = 0;
          return;
        }
        mu /= sw;
        double var = 0;
        for (size_t j = 0; j < s.value.size(); ++j)
          var += s.weight[j] * (s.value[j] - mu) * (s.value[j] - mu);
        out[v] = std::sqrt(var / sw);
      },
      64);
  return out;
}

// ---- §6.5 FMPD local roughness (Wang, Torkhani & Montanvert 2012, corrected) ---------------

constexpr double kFmpdMinWeight = 1e-4, kFmpdMaxWeight = 1000;
constexpr double kFmpdMinLr = 0.0005, kFmpdMaxLr = 0.2, kFmpdExponent = 0.15;

// Whether face f is a proper triangle with three non-zero edges and non-zero area: only such
// faces have defined corner angles.
bool fmpd_face(const TriMesh& m, Eigen::Index f) {
  if (!proper(m.F, f)) return false;
  const Vec3 a = position(m.V, m.F(f, 0)), b = position(m.V, m.F(f, 1)),
             c = position(m.V, m.F(f, 2));
  return (b - a).norm() > 0 && (c - b).norm() > 0 && (a - c).norm() > 0 &&
         (b - a).cross(c - a).norm() > 0;
}

// Angle and cotangent at corner p of the triangle (p, q, r).
double corner_angle(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 u = q - p, w = r - p;
  return std::atan2(u.cross(w).norm(), u.dot(w));
}
double corner_cot(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 u = q - p, w = r - p;
  return u.dot(w) / u.cross(w).norm();
}

Eigen::VectorXd fmpd(const TriMesh& m, const Adjacency& adj) {
  const Eigen::Index nf = m.F.rows();
  std::vector<char> good(static_cast<size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) good[f] = fmpd_face(m, f);

  // Cotangent weight of each edge: both opposite corners accumulated (every incident proper
  // face, in face order), then clamped. Edges of no proper face carry no weight.
  std::vector<double> w(static_cast<size_t>(adj.num_edges()), 0.0);
  std::vector<char> has_w(w.size(), 0);
  for (Eigen::Index f = 0; f < nf; ++f) {
    if (!good[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const int32_t p = m.F(f, k), q = m.F(f, (k + 1) % 3), r = m.F(f, (k + 2) % 3);
      const int32_t e = find_edge(adj, q, r);
      w[e] += 0.5 * corner_cot(position(m.V, p), position(m.V, q), position(m.V, r));
      has_w[e] = 1;
    }
  }
  for (size_t e = 0; e < w.size(); ++e)
    if (has_w[e]) w[e] = std::clamp(w[e], kFmpdMinWeight, kFmpdMaxWeight);

  // GC(v) = |2 pi - sum of the corner angles at v| (angle deficit, not area-normalised);
  // 0 for a vertex without a proper face.
  Eigen::VectorXd gc(m.V.rows());
  detail::parallel_for(m.V.rows(), [&](int64_t i) {
    const auto v = static_cast<int32_t>(i);
    double sum = 0;
    bool any = false;
    for (const int32_t f : adj.faces_of(v)) {
      if (!good[f]) continue;
      int k = 0;
      while (m.F(f, k) != v) ++k;
      sum += corner_angle(position(m.V, v), position(m.V, m.F(f, (k + 1) % 3)),
                          position(m.V, m.F(f, (k + 2) % 3)));
      any = true;
    }
    gc[v] = any ? std::abs(2 * std::numbers::pi - sum) : 0.0;
  });

  Eigen::VectorXd out(m.V.rows());
  detail::parallel_for(m.V.rows(), [&](int64_t i) {
    const auto v = static_cast<int32_t>(i);
    const auto nb = adj.neighbors_of(v);
    const auto ed = adj.edges_of(v);
    double sw = 0, swgc = 0;
    for (size_t j = 0; j < nb.size(); ++j)
      if (has_w[ed[j]]) {
        sw += w[ed[j]];
        swgc += w[ed[j]] * gc[nb[j]];
      }
    const double lr = sw > 0 ? std::abs(gc[v] - swgc / sw) : 0.0;
    out[v] = std::pow(std::clamp(lr, kFmpdMinLr, kFmpdMaxLr), kFmpdExponent);
  });
  return out;
}

void check_options(const EstimatorOptions& o) {
  auto fail = [](const std::string& what) { throw InvalidInput("estimate_roughness: " + what); };
  if (o.m2_scales < 1 || o.m2_scales > 10)
    fail("m2_scales must be in [1, 10], got " + std::to_string(o.m2_scales));
  if (!(o.m2_lambda > 0 && o.m2_lambda < 1))
    fail("m2_lambda must be in (0, 1), got " + std::to_string(o.m2_lambda));
  if (!(o.m2_mu > -1 && o.m2_mu < 0 && -o.m2_mu > o.m2_lambda))
    fail("m2_mu must be in (-1, 0) with |mu| > lambda, got " + std::to_string(o.m2_mu));
  if (!(o.cv_window > 0 && o.cv_window <= 1))
    fail("cv_window must be in (0, 1] (a fraction of L), got " + std::to_string(o.cv_window));
  if (!(o.cv_sigma > 0 && o.cv_sigma <= 1))
    fail("cv_sigma must be in (0, 1] (a fraction of L), got " + std::to_string(o.cv_sigma));
}

}  // namespace

std::string_view method_name(RoughnessMethod method) {
  for (const auto& [m, name] : kNames)
    if (m == method) return name;
  return "unknown";
}

std::string method_names() {
  std::string s;
  for (const auto& [m, name] : kNames) {
    if (!s.empty()) s += ", ";
    s += name;
  }
  return s;
}

RoughnessMethod parse_method(std::string_view name) {
  for (const auto& [m, n] : kNames)
    if (n == name) return m;
  throw InvalidInput("unknown roughness method '" + std::string(name) +
                     "'; valid: " + method_names());
}

namespace {
// A rival on the mesh in the unit box (every length below is a fraction of L), input order.
Eigen::VectorXd rival(const TriMesh& unit, const Adjacency& adj, RoughnessMethod method,
                      const EstimatorOptions& options) {
  switch (method) {
    case RoughnessMethod::GeometricLaplacian:
      return geometric_laplacian(unit, adj);
    case RoughnessMethod::M1:
      return dihedral_variance(unit, adj, options.m1_star);
    case RoughnessMethod::M2:
      return distance_variance(unit, adj, options);
    case RoughnessMethod::CurvatureVariance:
      return curvature_variance(unit, adj, options);
    case RoughnessMethod::Fmpd:
      return fmpd(unit, adj);
    case RoughnessMethod::Lavoue2009:
      break;
  }
  throw InvalidInput("estimate_roughness: unknown method");
}
}  // namespace

Eigen::VectorXd estimate_roughness(const TriMesh& mesh, RoughnessMethod method,
                                   const EstimatorOptions& options) {
  if (method == RoughnessMethod::Lavoue2009)
    return std::move(compute_roughness(mesh, options.lavoue2009).roughness);
  check_options(options);
  const TriMesh unit = unit_box_mesh(mesh);
  return rival(unit, build_adjacency(unit), method, options);
}

Eigen::VectorXd estimate_roughness(const PreparedMesh& p, RoughnessMethod method,
                                   const EstimatorOptions& options) {
  if (method == RoughnessMethod::Lavoue2009)
    return std::move(compute_roughness(p, options.lavoue2009).roughness);
  check_options(options);
  // The adjacency reads only the faces: that of the unit mesh is the input-order one.
  const TriMesh unit{unit_box_positions(p.mesh.V, p.report.bbox), p.mesh.F};
  return rival(unit, input_order_adjacency(p), method, options);
}

}  // namespace asperity
