// The proxy scale path (RoughnessPath::Proxy, docs/algorithms.md §8): close to the exact map on
// a mesh finer than eps, bit-identical for any thread count, opt-in (Exact stays the default
// and is what runs when the mesh is not fine enough), and clear errors for bad options.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/core/stats.h"
#include "asperity/core/threads.h"
#include "asperity/roughness/classes.h"
#include "asperity/roughness/roughness.h"
#include "shapes.h"
#include "threads_support.h"

namespace asperity {
namespace {

double pearson(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return pearson_correlation({a.data(), static_cast<size_t>(a.size())},
                             {b.data(), static_cast<size_t>(b.size())});
}

double class_agreement(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const TwoClasses ca = two_means({a.data(), static_cast<size_t>(a.size())});
  const TwoClasses cb = two_means({b.data(), static_cast<size_t>(b.size())});
  int64_t same = 0;
  for (size_t i = 0; i < ca.rough.size(); ++i) same += ca.rough[i] == cb.rough[i];
  return static_cast<double>(same) / static_cast<double>(ca.rough.size());
}

// A sphere of radius 0.5 (L = 1) with bumps of wavelength 0.25 on the cap z > 0 and vertex
// noise everywhere (a scan's): 4,002 vertices, edges of about 0.027 against eps = 0.12, so the
// proxy (h_p = 0.4 eps = 0.048) has about 3 times fewer vertices. Small for a sanitizer build.
TriMesh fine_noisy_sphere() {
  TriMesh m = shapes::geodesic_sphere(20, 0.5);
  shapes::displace(
      m, 0.015, shapes::bump_field(0.25, 3),
      [](const Eigen::Vector3d& p) { return p.normalized(); },
      [](const Eigen::Vector3d& p) { return p.z() > 0; });
  shapes::jitter(m, 0.003, 7);
  return m;
}

RoughnessOptions proxy_options() {
  RoughnessOptions o;
  o.scale = 0.12;
  o.path = RoughnessPath::Proxy;
  o.proxy.min_reduction = 1;  // the sphere is only 3.6 times finer than its proxy
  return o;
}

// The exact map of fine_noisy_sphere(), computed once for the tests that need it.
const Roughness& exact_map() {
  static const Roughness r = [] {
    RoughnessOptions o = proxy_options();
    o.path = RoughnessPath::Exact;
    return compute_roughness(fine_noisy_sphere(), o);
  }();
  return r;
}

// Default options run the exact path: on a mesh where the proxy does run (the sphere of
// exact_map(), with min_reduction 1), the default map is the Exact map bit for bit and not
// the proxy's.
// The proxy map of fine_noisy_sphere(), computed once for the tests that need it.
const Roughness& proxy_map() {
  static const Roughness r = compute_roughness(fine_noisy_sphere(), proxy_options());
  return r;
}

TEST(Proxy, ExactIsTheDefault) {
  RoughnessOptions o = proxy_options();
  o.path = RoughnessOptions{}.path;
  o.proxy = ProxyOptions{};
  o.proxy.min_reduction = 1;  // would let the proxy run, were it the default
  const Roughness r = compute_roughness(fine_noisy_sphere(), o);
  EXPECT_EQ(r.path, RoughnessPath::Exact);
  EXPECT_EQ(r.proxy_vertices, 0);
  EXPECT_EQ(r.roughness, exact_map().roughness);
  EXPECT_EQ(r.kav_smoothed, exact_map().kav_smoothed);
  const Roughness& proxy = proxy_map();
  ASSERT_EQ(proxy.path, RoughnessPath::Proxy);
  EXPECT_NE(r.roughness, proxy.roughness);
  EXPECT_STREQ(roughness_path_name(r.path), "exact");
  EXPECT_STREQ(roughness_path_name(RoughnessPath::Proxy), "proxy");
}

// With the default min_reduction the sphere is not fine enough: Proxy runs the exact path and
// says so, and its map is the exact one bit for bit.
TEST(Proxy, FallsBackToExactWhenTheMeshIsNotFineEnough) {
  RoughnessOptions proxy = proxy_options();
  proxy.proxy.min_reduction = 4;
  const Roughness& a = exact_map();
  const Roughness b = compute_roughness(fine_noisy_sphere(), proxy);
  EXPECT_EQ(b.path, RoughnessPath::Exact);
  EXPECT_EQ(b.proxy_vertices, 0);
  EXPECT_EQ(a.roughness, b.roughness);
  EXPECT_EQ(a.kav_smoothed, b.kav_smoothed);
}

// Measured: r = 0.992, classes agree on 97.7 % of the vertices, max |dR| / max R = 0.22, with
// 1,557 proxy vertices for 4,002 (bounds with a margin).
TEST(Proxy, CloseToTheExactMap) {
  const TriMesh m = fine_noisy_sphere();
  const Roughness& e = exact_map();
  const Roughness& p = proxy_map();
  ASSERT_EQ(p.path, RoughnessPath::Proxy);
  EXPECT_GT(p.proxy_vertices, 0);
  EXPECT_LT(p.proxy_vertices, m.V.rows() / 2);
  EXPECT_EQ(p.proxy_unreached, 0);
  EXPECT_EQ(p.k_max, e.k_max);  // k_max of the original mesh is exact on both paths
  EXPECT_GE(p.roughness.minCoeff(), 0.0);
  EXPECT_TRUE(p.roughness.allFinite());
  EXPECT_GT(pearson(e.roughness, p.roughness), 0.98);
  EXPECT_GT(class_agreement(e.roughness, p.roughness), 0.96);
  EXPECT_LT((e.roughness - p.roughness).cwiseAbs().maxCoeff(), 0.35 * e.roughness.maxCoeff());
}

TEST(Proxy, BitIdenticalForOneAndTwoThreads) {
  if (!test_support::two_threads_available()) GTEST_SKIP() << test_support::kNoTwoThreads;
  const TriMesh m = fine_noisy_sphere();
  RoughnessOptions o = proxy_options();
  o.threads = 1;
  const Roughness one = compute_roughness(m, o);
  o.threads = 2;
  const Roughness two = compute_roughness(m, o);
  ASSERT_EQ(one.path, RoughnessPath::Proxy);
  EXPECT_EQ(one.roughness, two.roughness);
  EXPECT_EQ(one.kav, two.kav);
  EXPECT_EQ(one.kav_smoothed, two.kav_smoothed);
  EXPECT_EQ(one.k_max_smoothed, two.k_max_smoothed);
}

// Isolated vertices, a zero-area face and a far-away component far smaller than the proxy's
// edge: finite values, R = 0 where nothing could be smoothed.
TEST(Proxy, DegenerateInputHasADefinedResult) {
  TriMesh m = fine_noisy_sphere();
  const auto n = static_cast<int32_t>(m.V.rows());
  m.V.conservativeResize(n + 5, 3);
  m.V.row(n) << 3, 3, 3;                    // isolated
  m.V.row(n + 1) << 0.7, 0.7, 0.7;          // a tiny triangle
  m.V.row(n + 2) << 0.7001, 0.7, 0.7;       //
  m.V.row(n + 3) << 0.7, 0.7001, 0.7;       //
  m.V.row(n + 4) << 0.70005, 0.70005, 0.7;  // and a zero-area face with it
  const auto f = static_cast<int32_t>(m.F.rows());
  m.F.conservativeResize(f + 2, 3);
  m.F.row(f) << n + 1, n + 2, n + 3;
  m.F.row(f + 1) << n + 2, n + 3, n + 4;
  const Roughness r = compute_roughness(m, proxy_options());
  ASSERT_EQ(r.path, RoughnessPath::Proxy);
  EXPECT_TRUE(r.roughness.allFinite());
  EXPECT_TRUE(r.kav.allFinite());
  EXPECT_TRUE(r.kav_smoothed.allFinite());
  EXPECT_EQ(r.roughness[n], 0.0);
  EXPECT_GE(r.roughness.minCoeff(), 0.0);
}

TEST(Proxy, RejectsBadOptions) {
  const TriMesh m = shapes::geodesic_sphere(4, 0.5);
  RoughnessOptions o = proxy_options();
  for (const double edge : {0.05, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    o.proxy.edge = edge;
    EXPECT_THROW(compute_roughness(m, o), InvalidInput) << edge;
  }
  o = proxy_options();
  for (const double reduction : {0.5, 1e7, std::numeric_limits<double>::quiet_NaN()}) {
    o.proxy.min_reduction = reduction;
    EXPECT_THROW(compute_roughness(m, o), InvalidInput) << reduction;
  }
  o = proxy_options();
  o.path = static_cast<RoughnessPath>(7);
  EXPECT_THROW(compute_roughness(m, o), InvalidInput);
  // The proxy's options are not checked on the exact path: they are ignored there, so the
  // map is the one of valid proxy options, bit for bit.
  o = RoughnessOptions{};
  o.scale = 0.1;
  const Roughness valid = compute_roughness(m, o);
  o.proxy.edge = 0;
  o.proxy.min_reduction = -3;
  const Roughness ignored = compute_roughness(m, o);
  EXPECT_EQ(ignored.path, RoughnessPath::Exact);
  EXPECT_EQ(ignored.roughness, valid.roughness);
  EXPECT_EQ(ignored.kav_smoothed, valid.kav_smoothed);
}

}  // namespace
}  // namespace asperity
