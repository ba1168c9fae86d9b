// MSDM2 (Lavoué 2011) as the author's MEPP2 code computes it (spec §8, §2.2, §3.2); every
// place where this differs from MEPP2 or had to choose is listed in docs/metrics.md.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/metrics/msdm2.h"
#include "core/parallel.h"
#include "metrics/closest_point.h"
#include "metrics/mepp_curvature.h"

namespace asperity {
namespace {

using Vec = Eigen::Vector3d;

Vec pos(const Positions& P, int32_t v) {
  return P.row(v).transpose();
}

// Clips v (starting at p) to the sphere (o, r), the MSDM2 window's version (MEPP2 msdm2.h):
// zero length, a missing or negative root count as "cut" without clipping; a parameter
// below 1e-16 becomes 0.01.
bool clip_window(const Vec& o, double r, const Vec& p, Vec& v) {
  const Vec w = p - o;
  const double a = v.dot(v);
  const double b = 2.0 * v.dot(w);
  const double c = w.dot(w) - r * r;
  const double delta = b * b - 4 * a * c;
  if (a == 0) return true;
  if (delta < 0) return true;
  double t = (-b + std::sqrt(delta)) / (2.0 * a);
  if (t < 0.0) return true;
  if (t >= 1.0) return false;
  if (t < 1.e-16) t = 0.01;
  v = v * t;
  return true;
}

// One directed MSDM2 computation: local values on `a` (the evaluated mesh), matched onto
// the surface of `b`.
struct Directed {
  double value = 0;
  Eigen::VectorXd local;
};

struct WindowScratch {
  std::vector<int32_t> stamp;
  int32_t current = 0;
  std::vector<int32_t> stack;
  std::vector<Vec> p1, p2;
  std::vector<double> c1, c2, w1, w2;
  explicit WindowScratch(Eigen::Index n) : stamp(n, -1) {}
};

Directed directed_msdm2(const TriMesh& a, const TriMesh& b, int scales) {
  const Eigen::Index n = a.V.rows();
  const double L = bounding_box(a).max_side();  // MEPP2: the evaluated mesh's box
  const Adjacency adj_a = build_adjacency(a), adj_b = build_adjacency(b);
  const Positions normals_a = detail::mepp_face_normals(a),
                  normals_b = detail::mepp_face_normals(b);

  std::vector<char> used(n, 0);
  for (Eigen::Index f = 0; f < a.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) used[a.F(f, k)] = 1;

  // Matching, once: closest point of b's surface to every vertex of a, and its face.
  double edge_sum = 0;
  for (Eigen::Index f = 0; f < b.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      edge_sum += (b.V.row(b.F(f, k)) - b.V.row(b.F(f, (k + 1) % 3))).norm();
  const double mean_edge_b = edge_sum / static_cast<double>(3 * b.F.rows());
  const detail::ClosestFaceGrid grid(b, 2 * mean_edge_b);
  Positions matched(n, 3);
  std::vector<int32_t> matched_face(n, -1);
  detail::parallel_for(n, [&](int64_t v) {
    const detail::ClosestFacePoint c = grid.nearest(pos(a.V, static_cast<int32_t>(v)));
    matched.row(v) = c.point.transpose();
    matched_face[v] = c.face;
  });

  Eigen::VectorXd acc = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd c_a(n), c_match(n);
  double radius_curvature = 0.002;  // accumulated as in MEPP2: 0.002, +0.001 per scale
  for (int level = 0; level < scales; ++level) {
    const double rho = L * radius_curvature;
    const detail::MeppCurvature ka = detail::mepp_curvature(a, adj_a, normals_a, rho);
    const detail::MeppCurvature kb = detail::mepp_curvature(b, adj_b, normals_b, rho);
    // Field c = (|kmax| + |kmin|) / 2 in 1/L units (kmax >= 0 already).
    auto field = [&](const detail::MeppCurvature& k, Eigen::Index v) {
      return (k.k_max[v] * L + std::abs(k.k_min[v] * L)) / 2.;
    };
    for (Eigen::Index v = 0; v < n; ++v) c_a[v] = field(ka, v);
    Eigen::VectorXd c_b(b.V.rows());
    for (Eigen::Index v = 0; v < b.V.rows(); ++v) c_b[v] = field(kb, v);

    // c_b at the matched points: corner values weighted by the Heron areas of the three
    // sub-triangles formed with the *unprojected* vertex of a (MEPP2's quirk).
    detail::parallel_for(n, [&](int64_t v) {
      const int32_t f = matched_face[v];
      const Vec p = pos(a.V, static_cast<int32_t>(v));
      const Vec x1 = pos(b.V, b.F(f, 0)), x2 = pos(b.V, b.F(f, 1)), x3 = pos(b.V, b.F(f, 2));
      const double l1 = std::sqrt((x3 - x2).dot(x3 - x2)), l2 = std::sqrt((x1 - x3).dot(x1 - x3)),
                   l3 = std::sqrt((x1 - x2).dot(x1 - x2));
      const double t1 = std::sqrt((x1 - p).dot(x1 - p)), t2 = std::sqrt((x2 - p).dot(x2 - p)),
                   t3 = std::sqrt((x3 - p).dot(x3 - p));
      const double s1 = (l1 + t2 + t3) / 2, s2 = (t1 + l2 + t3) / 2, s3 = (t1 + t2 + l3) / 2;
      double a1 = s1 * (s1 - l1) * (s1 - t3) * (s1 - t2);
      double a2 = s2 * (s2 - l2) * (s2 - t3) * (s2 - t1);
      double a3 = s3 * (s3 - l3) * (s3 - t1) * (s3 - t2);
      a1 = a1 > 0 ? std::sqrt(a1) : 0;
      a2 = a2 > 0 ? std::sqrt(a2) : 0;
      a3 = a3 > 0 ? std::sqrt(a3) : 0;
      const double k1 = c_b[b.F(f, 0)], k2 = c_b[b.F(f, 1)], k3 = c_b[b.F(f, 2)];
      // A single non-zero weight (a vertex lying on a corner) gives that corner's value
      // exactly, instead of (a1 k1) / a1, which may be off by one ulp.
      if (a2 == 0 && a3 == 0 && a1 > 0)
        c_match[v] = k1;
      else if (a1 == 0 && a3 == 0 && a2 > 0)
        c_match[v] = k2;
      else if (a1 == 0 && a2 == 0 && a3 > 0)
        c_match[v] = k3;
      else if (a1 + a2 + a3 > 0)
        c_match[v] = (a1 * k1 + a2 * k2 + a3 * k3) / (a1 + a2 + a3);
      else
        c_match[v] = (k1 + k2 + k3) / 3;
    });

    const double h = radius_curvature * 5 * L;  // window radius
    const double sigma = h / 2;
    const double gauss = 1 / sigma / std::sqrt(2 * 3.141592);  // MEPP2's constants
    detail::parallel_for(
        n, [&] { return WindowScratch(n); },
        [&](int64_t vi, WindowScratch& s) {
          const auto v = static_cast<int32_t>(vi);
          if (!used[v]) return;
          const Vec o = pos(a.V, v), om = matched.row(v).transpose();
          ++s.current;
          s.stack.clear();
          s.p1.clear();
          s.p2.clear();
          s.c1.clear();
          s.c2.clear();
          s.stamp[v] = s.current;
          s.stack.push_back(v);
          s.c1.push_back(c_a[v]);
          s.p1.push_back(o);
          s.c2.push_back(c_match[v]);
          s.p2.push_back(om);
          while (!s.stack.empty()) {
            const int32_t P = s.stack.back();
            s.stack.pop_back();
            const Vec p = pos(a.V, P), pm = matched.row(P).transpose();
            for (const int32_t w : adj_a.neighbors_of(P)) {
              const Vec pw = pos(a.V, w), pwm = matched.row(w).transpose();
              Vec e = pw - p;
              const Vec em = pwm - pm;
              if (!(P == v || e.dot(p - o) > 0.0)) continue;
              const Vec e_full = e;
              const double len_old = std::sqrt(e.dot(e));
              const bool cut = clip_window(o, h, p, e);
              const double len_edge = std::sqrt(e.dot(e));
              if (!cut) {
                if (s.stamp[w] == s.current) continue;  // a second arrival is dropped
                s.stamp[w] = s.current;
                s.stack.push_back(w);
              }
              if (len_old != 0 && cut) {
                const double t = len_edge / len_old;
                s.c1.push_back((1 - t) * c_a[P] + t * c_a[w]);
                // p + t e_full rather than MEPP2's p + (clipped e): the same point up to an
                // ulp, computed like the matched one so identical meshes give equal samples.
                s.p1.push_back(p + t * e_full);
                s.c2.push_back((1 - t) * c_match[P] + t * c_match[w]);
                s.p2.push_back(pm + t * em);
              } else {
                s.c1.push_back(c_a[w]);
                s.p1.push_back(pw);
                s.c2.push_back(c_match[w]);
                s.p2.push_back(pwm);
              }
            }
          }

          // Gaussian-weighted statistics; the covariance is normalised by sum w1 (MEPP2).
          const size_t m = s.p1.size();
          s.w1.resize(m);
          s.w2.resize(m);
          double sw1 = 0, sw2 = 0, sc1 = 0, sc2 = 0;
          for (size_t i = 0; i < m; ++i) {
            const Vec d1 = s.p1[i] - o, d2 = s.p2[i] - om;
            const double r1 = std::sqrt(d1.dot(d1)), r2 = std::sqrt(d2.dot(d2));
            s.w1[i] = gauss * std::exp(-(r1 * r1) / 2 / sigma / sigma);
            s.w2[i] = gauss * std::exp(-(r2 * r2) / 2 / sigma / sigma);
            sw1 += s.w1[i];
            sc1 += s.c1[i] * s.w1[i];
            sw2 += s.w2[i];
            sc2 += s.c2[i] * s.w2[i];
          }
          const double mu1 = sc1 / sw1, mu2 = sc2 / sw2;
          double var1 = 0, var2 = 0, cov = 0;
          for (size_t i = 0; i < m; ++i) {
            const double d1 = s.c1[i] - mu1, d2 = s.c2[i] - mu2;
            var1 += s.w1[i] * (d1 * d1);
            var2 += s.w2[i] * (d2 * d2);
            // w2 (d1 d2), not MEPP2's (w2 d1) d2: the same association as the variances,
            // so identical windows give cov == var1 bit for bit.
            cov += s.w2[i] * (d1 * d2);
          }
          var1 /= sw1;
          var2 /= sw2;
          cov /= sw1;
          const double sd1 = std::sqrt(var1), sd2 = std::sqrt(var2);
          // sigma1 sigma2 as sqrt(var1 var2): equals var1 exactly when var1 == var2, so
          // the structure term of identical windows is exactly 0.
          const double sd12 = var1 == var2 ? var1 : std::sqrt(var1 * var2);
          const double f1 = std::fabs(mu1 - mu2) / (std::max(mu1, mu2) + 1);
          const double f2 = std::fabs(sd1 - sd2) / (std::max(sd1, sd2) + 1);
          const double f3 = std::fabs(sd12 - cov) / (sd12 + 1);
          acc[v] += (f1 + f2 + 0.5 * f3) / (2. + 0.5);
        },
        64);
    radius_curvature += 0.001;
  }

  Directed out;
  out.local = Eigen::VectorXd::Zero(n);
  double sum = 0;
  int64_t count = 0;
  for (Eigen::Index v = 0; v < n; ++v) {  // serial: a fixed summation order
    if (!used[v]) continue;
    out.local[v] = acc[v] / scales;
    sum += std::pow(out.local[v], 3);
    ++count;
  }
  out.value = std::pow(sum / static_cast<double>(count), 1. / 3.);
  return out;
}

void require_manifold(const TriMesh& m, const char* which) {
  require_valid(m);
  const MeshReport r = analyze(m);
  if (r.non_manifold_edges || r.non_manifold_vertices)
    throw InvalidInput(std::string("msdm2: the ") + which + " mesh is non-manifold (" +
                       std::to_string(r.non_manifold_edges) + " edges, " +
                       std::to_string(r.non_manifold_vertices) + " vertices)");
}

}  // namespace

Msdm2Result compute_msdm2(const TriMesh& reference, const TriMesh& test, const Msdm2Options& o) {
  if (o.scales < 1 || o.scales > 10)
    throw InvalidInput("msdm2: scales must be in [1, 10], got " + std::to_string(o.scales));
  require_manifold(reference, "reference");
  require_manifold(test, "test");
  Msdm2Result r;
  if (reference.V == test.V && reference.F == test.F) {  // shortcut; the arithmetic gives 0 too
    r.local = Eigen::VectorXd::Zero(test.V.rows());
    return r;
  }
  const Directed t2r = directed_msdm2(test, reference, o.scales);
  const Directed r2t = directed_msdm2(reference, test, o.scales);
  r.test_to_reference = t2r.value;
  r.reference_to_test = r2t.value;
  r.local = t2r.local;
  switch (o.direction) {
    case Msdm2Direction::Symmetric:
      r.value = (t2r.value + r2t.value) / 2;
      break;
    case Msdm2Direction::TestToReference:
      r.value = t2r.value;
      break;
    case Msdm2Direction::ReferenceToTest:
      r.value = r2t.value;
      break;
  }
  return r;
}

}  // namespace asperity
