#include "asperity/metrics/msdm.h"

#include <cmath>
#include <span>
#include <vector>

#include "asperity/core/adjacency.h"
#include "asperity/core/errors.h"
#include "asperity/core/toolkit.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/window.h"
#include "core/parallel.h"

namespace asperity {
namespace {

// One sample of a window: its Gaussian weight and both meshes' fields there.
struct WindowSample {
  double w, own, other;
};

void collect(const Window& win, const Positions& P, const Eigen::Vector3d& centre,
             const Eigen::VectorXd& own, const Eigen::VectorXd& other, double two_sigma2,
             std::vector<WindowSample>& out) {
  out.clear();
  for (const int32_t v : win.vertices) {
    const double d2 = (P.row(v).transpose() - centre).squaredNorm();
    out.push_back({std::exp(-d2 / two_sigma2), own[v], other[v]});
  }
  for (const EdgePoint& e : win.edge_points) {
    const Eigen::Vector3d a = P.row(e.inside).transpose(), b = P.row(e.outside).transpose();
    const double d2 = (a + e.t * (b - a) - centre).squaredNorm();
    out.push_back({std::exp(-d2 / two_sigma2), (1 - e.t) * own[e.inside] + e.t * own[e.outside],
                   (1 - e.t) * other[e.inside] + e.t * other[e.outside]});
  }
}

}  // namespace

namespace {

// `prepared`, when given, is `reference` prepared: its box and adjacency are taken from it.
MsdmResult msdm(const TriMesh& reference, const TriMesh& test, const MsdmOptions& o,
                const PreparedMesh* prepared) {
  if (reference.V.rows() != test.V.rows() || reference.F.rows() != test.F.rows() ||
      reference.F != test.F)
    throw InvalidInput(
        "msdm needs identical connectivity and vertex order (use msdm2 for other meshes)");
  if (!(o.curvature_radius > 0 && o.window_radius > 0 && o.sigma > 0))
    throw InvalidInput("msdm: radii and sigma must be positive");

  // Both meshes in the reference's L units (the same similarity for both).
  const BoundingBox box = prepared ? prepared->report.bbox : bounding_box(reference);
  const TriMesh x{unit_box_positions(reference.V, box), reference.F},
      y{unit_box_positions(test.V, box), test.F};
  // Shared: same faces (an adjacency depends on the faces and the vertex count only).
  const Adjacency adj = prepared ? input_order_adjacency(*prepared) : build_adjacency(x);
  const CurvatureOptions copt{.radius_absolute = o.curvature_radius, .directions = false};
  auto field = [&](const TriMesh& m) {
    const Curvature c = compute_curvature(m, adj, copt);
    return Eigen::VectorXd(0.5 * (c.k_max.cwiseAbs() + c.k_min.cwiseAbs()));
  };
  const Eigen::VectorXd cx = field(x), cy = field(y);
  const double two_sigma2 = 2 * o.sigma * o.sigma;
  const double k = o.stabilisers ? 1.0 : 0.0;

  struct Scratch {
    WindowBuilder builder;
    std::vector<WindowSample> samples;
  };
  MsdmResult r;
  r.local.resize(x.V.rows());
  detail::parallel_for(
      x.V.rows(),
      [&] {
        return Scratch{WindowBuilder(adj), {}};
      },
      [&](int64_t i, Scratch& s) {
        const auto v = static_cast<int32_t>(i);
        // Window on X: its own moments (mean, variance of cx) and the covariance with cy at
        // the same samples; then the same on Y.
        double mean[2], var[2], cov[2];
        for (int side = 0; side < 2; ++side) {
          const TriMesh& m = side == 0 ? x : y;
          const Eigen::VectorXd& own = side == 0 ? cx : cy;
          const Eigen::VectorXd& other = side == 0 ? cy : cx;
          collect(s.builder.build(m.V, v, o.window_radius), m.V, m.V.row(v).transpose(), own, other,
                  two_sigma2, s.samples);
          double sw = 0, so = 0, st = 0;
          for (const WindowSample& q : s.samples) {
            sw += q.w;
            so += q.w * q.own;
            st += q.w * q.other;
          }
          const double mo = so / sw, mt = st / sw;
          double vo = 0, c = 0;
          for (const WindowSample& q : s.samples) {
            vo += q.w * (q.own - mo) * (q.own - mo);
            c += q.w * (q.own - mo) * (q.other - mt);
          }
          mean[side] = mo;
          var[side] = vo / sw;
          cov[side] = c / sw;
        }
        const double sx = std::sqrt(var[0]), sy = std::sqrt(var[1]);
        const double sxsy = std::sqrt(var[0] * var[1]);  // == var exactly when var[0] == var[1]
        const double sxy = 0.5 * (cov[0] + cov[1]);
        auto ratio = [&](double num, double den) { return den + k > 0 ? num / (den + k) : 0.0; };
        const double lum = ratio(std::abs(mean[0] - mean[1]), std::max(mean[0], mean[1]));
        const double con = ratio(std::abs(sx - sy), std::max(sx, sy));
        const double str = ratio(std::abs(sxsy - sxy), sxsy);
        r.local[v] =
            std::cbrt(0.4 * lum * lum * lum + 0.4 * con * con * con + 0.2 * str * str * str);
      },
      64);
  double sum = 0;
  for (Eigen::Index v = 0; v < r.local.size(); ++v) sum += std::pow(r.local[v], 3);
  r.value = std::cbrt(sum / static_cast<double>(r.local.size()));
  return r;
}

}  // namespace

MsdmResult compute_msdm(const TriMesh& reference, const TriMesh& test, const MsdmOptions& o) {
  return msdm(reference, test, o, nullptr);
}

MsdmResult compute_msdm(const PreparedMesh& reference, const TriMesh& test, const MsdmOptions& o) {
  return msdm(reference.mesh, test, o, &reference);
}

}  // namespace asperity
