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
#include "asperity/core/toolkit.h"
#include "asperity/core/visit_stamp.h"
#include "asperity/metrics/msdm2.h"
#include "core/parallel.h"
#include "metrics/closest_point.h"
#include "metrics/mepp_curvature.h"

namespace asperity {
namespace {

using Vec = Eigen::Vector3d;

// Clips v (starting at p) to the sphere (o, r), the MSDM2 window's version (MEPP2 msdm2.h):
// zero length, a missing or negative root count as "cut" without clipping; a parameter
// below 1e-16 becomes 0.01.
bool clip_window(const Vec& o, double r, const Vec& p, Vec& v) {
  const detail::MeppRoot root = detail::mepp_sphere_root(o, r, p, v);
  if (root.a == 0) return true;
  if (root.delta < 0) return true;
  double t = root.t;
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
  VisitStamp seen;
  std::vector<int32_t> stack;
  std::vector<Vec> p1, p2;
  std::vector<double> c1, c2, w1, w2;
  explicit WindowScratch(Eigen::Index n) : seen(static_cast<size_t>(n)) {}
};

// What MSDM2 needs of one mesh, built once for both directions.
struct Side {
  // `prepared`, when given, is `m` prepared: its box and adjacency are taken from it.
  explicit Side(const TriMesh& m, const PreparedMesh* prepared = nullptr)
      : mesh(m),
        L((prepared ? prepared->report.bbox : bounding_box(m)).max_side()),
        adjacency(prepared ? input_order_adjacency(*prepared) : build_adjacency(m)),
        normals(detail::mepp_face_normals(m)),
        used(referenced_mask(m)) {}
  const TriMesh& mesh;
  double L;  ///< MEPP2 takes the curvature radii and windows from the evaluated mesh's box
  Adjacency adjacency;
  Positions normals;
  std::vector<uint8_t> used;
};

// Field c = (|kmax| + |kmin|) / 2 in units 1/L (kmax >= 0 already).
Eigen::VectorXd curvature_field(const detail::MeppCurvature& k, double L) {
  Eigen::VectorXd c(k.k_max.size());
  for (Eigen::Index v = 0; v < c.size(); ++v)
    c[v] = (k.k_max[v] * L + std::abs(k.k_min[v] * L)) / 2.;
  return c;
}

// The fields of one scale for one direction: on the evaluated mesh a and on the other b,
// both from curvatures at the radius given by a's box.
struct ScaleFields {
  Eigen::VectorXd a, b;
};

Directed directed_msdm2(const Side& sa, const Side& sb, const std::vector<ScaleFields>& fields) {
  const TriMesh& a = sa.mesh;
  const TriMesh& b = sb.mesh;
  const Eigen::Index n = a.V.rows();
  const double L = sa.L;
  const Adjacency& adj_a = sa.adjacency;
  const std::vector<uint8_t>& used = sa.used;
  const auto scales = static_cast<int>(fields.size());

  // Matching, once: closest point of b's surface to every vertex of a, and its face.
  const detail::ClosestFaceGrid grid(b, 2 * mean_face_side_length(b));
  Positions matched(n, 3);
  std::vector<int32_t> matched_face(n, -1);
  detail::parallel_for(n, [&](int64_t v) {
    const detail::ClosestFacePoint c = grid.nearest(position(a.V, static_cast<int32_t>(v)));
    matched.row(v) = c.point.transpose();
    matched_face[v] = c.face;
  });

  Eigen::VectorXd acc = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd c_match(n);
  double radius_curvature = 0.002;  // accumulated as in MEPP2: 0.002, +0.001 per scale
  for (int level = 0; level < scales; ++level) {
    const Eigen::VectorXd& c_a = fields[static_cast<size_t>(level)].a;
    const Eigen::VectorXd& c_b = fields[static_cast<size_t>(level)].b;

    // c_b at the matched points: corner values weighted by the Heron areas of the three
    // sub-triangles formed with the *unprojected* vertex of a (MEPP2's quirk).
    detail::parallel_for(n, [&](int64_t v) {
      const int32_t f = matched_face[v];
      const Vec p = position(a.V, static_cast<int32_t>(v));
      const Vec x1 = position(b.V, b.F(f, 0)), x2 = position(b.V, b.F(f, 1)),
                x3 = position(b.V, b.F(f, 2));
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
          const Vec o = position(a.V, v), om = matched.row(v).transpose();
          s.seen.begin();
          s.stack.clear();
          s.p1.clear();
          s.p2.clear();
          s.c1.clear();
          s.c2.clear();
          s.seen.mark(v);
          s.stack.push_back(v);
          s.c1.push_back(c_a[v]);
          s.p1.push_back(o);
          s.c2.push_back(c_match[v]);
          s.p2.push_back(om);
          while (!s.stack.empty()) {
            const int32_t P = s.stack.back();
            s.stack.pop_back();
            const Vec p = position(a.V, P), pm = matched.row(P).transpose();
            for (const int32_t w : adj_a.neighbors_of(P)) {
              const Vec pw = position(a.V, w), pwm = matched.row(w).transpose();
              Vec e = pw - p;
              const Vec em = pwm - pm;
              if (!(P == v || e.dot(p - o) > 0.0)) continue;
              const Vec e_full = e;
              const double len_old = std::sqrt(e.dot(e));
              const bool cut = clip_window(o, h, p, e);
              const double len_edge = std::sqrt(e.dot(e));
              if (!cut) {
                if (!s.seen.visit(w)) continue;  // a second arrival is dropped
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

// `valid`: the mesh is a PreparedMesh's, checked already.
void require_manifold(const TriMesh& m, const MeshReport* report, const char* which,
                      bool valid = false) {
  if (!valid) require_valid(m);
  asperity::require_manifold(report ? *report : analyze(m), std::string("msdm2: the ") + which,
                             "the closest-point matching needs a manifold");
}

// Curvature fields of every scale for both directions. Each direction takes its radii from
// its evaluated mesh's box (MEPP2), so a mesh's curvature is computed once per scale when
// both boxes have the same largest side, and once per scale and direction otherwise.
void scale_fields(const Side& ref, const Side& test, int scales, std::vector<ScaleFields>& t2r,
                  std::vector<ScaleFields>& r2t) {
  t2r.resize(static_cast<size_t>(scales));
  r2t.resize(static_cast<size_t>(scales));
  auto curvature = [](const Side& s, double rho) {
    return detail::mepp_curvature(s.mesh, s.adjacency, s.normals, rho);
  };
  double radius_curvature = 0.002;  // accumulated as in directed_msdm2
  for (size_t level = 0; level < static_cast<size_t>(scales); ++level) {
    const double rho_t = test.L * radius_curvature;
    t2r[level] = {curvature_field(curvature(test, rho_t), test.L),
                  curvature_field(curvature(ref, rho_t), test.L)};
    if (ref.L == test.L) {
      r2t[level] = {t2r[level].b, t2r[level].a};
    } else {
      const double rho_r = ref.L * radius_curvature;
      r2t[level] = {curvature_field(curvature(ref, rho_r), ref.L),
                    curvature_field(curvature(test, rho_r), ref.L)};
    }
    radius_curvature += 0.001;
  }
}

// `prepared`, when given, is `reference` prepared and `reference_report` its report.
Msdm2Result msdm2(const TriMesh& reference, const TriMesh& test, const Msdm2Options& o,
                  const MeshReport* reference_report, const MeshReport* test_report,
                  const PreparedMesh* prepared) {
  if (o.scales < 1 || o.scales > 10)
    throw InvalidInput("msdm2: scales must be in [1, 10], got " + std::to_string(o.scales));
  require_manifold(reference, reference_report, "reference", prepared != nullptr);
  require_manifold(test, test_report, "test");
  {
    // MSDM2 is a ratio of curvatures, so scaling both meshes alike changes nothing; far from
    // L = 1 (squared distances overflow beyond about 1e154 and underflow below 1e-154, where
    // the closest-point search then never settles) both are scaled by a power of two, which
    // is exact.
    int e = 0;
    std::frexp((prepared ? prepared->report.bbox : bounding_box(reference)).max_side(), &e);
    if (e > 256 || e < -256) {
      TriMesh ref = reference, tst = test;
      ref.V *= std::ldexp(1.0, -e);
      tst.V *= std::ldexp(1.0, -e);
      return msdm2(ref, tst, o, reference_report, test_report, nullptr);
    }
  }
  Msdm2Result r;
  // Shortcut (the arithmetic gives 0 too); Eigen's == requires equal sizes.
  if (reference.V.rows() == test.V.rows() && reference.F.rows() == test.F.rows() &&
      reference.V == test.V && reference.F == test.F) {
    r.local = Eigen::VectorXd::Zero(test.V.rows());
    return r;
  }
  const Side ref_side(reference, prepared), test_side(test);
  std::vector<ScaleFields> fields_t2r, fields_r2t;
  scale_fields(ref_side, test_side, o.scales, fields_t2r, fields_r2t);
  const Directed t2r = directed_msdm2(test_side, ref_side, fields_t2r);
  const Directed r2t = directed_msdm2(ref_side, test_side, fields_r2t);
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

}  // namespace

Msdm2Result compute_msdm2(const TriMesh& reference, const TriMesh& test, const Msdm2Options& o,
                          const MeshReport* reference_report, const MeshReport* test_report) {
  return msdm2(reference, test, o, reference_report, test_report, nullptr);
}

Msdm2Result compute_msdm2(const PreparedMesh& reference, const TriMesh& test, const Msdm2Options& o,
                          const MeshReport* test_report) {
  return msdm2(reference.mesh, test, o, &reference.report, test_report, &reference);
}

}  // namespace asperity
