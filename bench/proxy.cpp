// The proxy scale path (RoughnessPath::Proxy) against the exact map, in one process: the two
// run alternately REPEAT times (so that a machine loaded by others slows both alike), and the
// medians of their times are compared; then the deviation of the proxy map from the exact one.
//
//   asperity_bench_proxy MESH SCALE [REPEAT=1] [EDGE=0.4] [MIN_REDUCTION=1]
//
// EDGE is ProxyOptions::edge (proxy edge length / eps). MIN_REDUCTION defaults to 1 here (the
// library's default is 4) so that the proxy is measured even where the library would fall back
// to the exact path; the line "library default" says what the default options would run.
// Deviation: Pearson r of R; |R_proxy - R_exact| / max R_exact at the 99th percentile and at
// the maximum; agreement of the rough / smooth classes (two_means on each map).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "asperity/core/mesh.h"
#include "asperity/core/stats.h"
#include "asperity/core/timing.h"
#include "asperity/core/toolkit.h"
#include "asperity/io/mesh_io.h"
#include "asperity/roughness/classes.h"
#include "asperity/roughness/roughness.h"

namespace {
using Clock = std::chrono::steady_clock;

double pearson(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return asperity::pearson_correlation(asperity::span_of(a), asperity::span_of(b));
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 6) {
    std::fprintf(stderr,
                 "usage: asperity_bench_proxy MESH SCALE [REPEAT=1] [EDGE=0.4] "
                 "[MIN_REDUCTION=1]\n");
    return 2;
  }
  try {
    const asperity::TriMesh mesh = asperity::read_mesh(argv[1]);
    asperity::RoughnessOptions exact;
    exact.scale = std::stod(argv[2]);
    const int repeat = argc > 3 ? std::stoi(argv[3]) : 1;
    asperity::RoughnessOptions proxy = exact;
    proxy.path = asperity::RoughnessPath::Proxy;
    if (argc > 4) proxy.proxy.edge = std::stod(argv[4]);
    proxy.proxy.min_reduction = argc > 5 ? std::stod(argv[5]) : 1.0;
    asperity::RoughnessOptions library_default = exact;
    library_default.path = asperity::RoughnessPath::Proxy;
    library_default.proxy.edge = proxy.proxy.edge;
    std::printf("%s: %lld vertices, eps %g, proxy edge %g eps, %d repetitions\n", argv[1],
                static_cast<long long>(mesh.V.rows()), exact.scale, proxy.proxy.edge, repeat);

    std::vector<double> t_exact, t_proxy, c_exact, c_proxy;
    asperity::Roughness re, rp;
    for (int k = 0; k < std::max(1, repeat); ++k) {
      double c0 = asperity::cpu_seconds();
      auto t0 = Clock::now();
      re = asperity::compute_roughness(mesh, exact);
      t_exact.push_back(asperity::seconds_since(t0));
      c_exact.push_back(asperity::cpu_seconds() - c0);
      c0 = asperity::cpu_seconds();
      t0 = Clock::now();
      rp = asperity::compute_roughness(mesh, proxy);
      t_proxy.push_back(asperity::seconds_since(t0));
      c_proxy.push_back(asperity::cpu_seconds() - c0);
      std::printf("  run %d: exact %.3f s, proxy %.3f s\n", k + 1, t_exact.back(), t_proxy.back());
    }
    const auto& tp = rp.timings;
    std::printf("proxy: path %s, %lld vertices, %lld faces, %lld unreached\n",
                asperity::roughness_path_name(rp.path), static_cast<long long>(rp.proxy_vertices),
                static_cast<long long>(rp.proxy_faces), static_cast<long long>(rp.proxy_unreached));
    std::printf(
        "proxy stages (last run): curvature %.3f, build %.3f, smoothing %.3f, windows %.3f, "
        "transfer %.3f s\n",
        tp.curvature, tp.proxy_build, tp.smoothing, tp.windows, tp.proxy_transfer);
    {
      const asperity::Roughness d = asperity::compute_roughness(mesh, library_default);
      std::printf("library default (min_reduction %g): runs %s\n",
                  library_default.proxy.min_reduction, asperity::roughness_path_name(d.path));
    }
    const double te = asperity::percentile(t_exact, 50), tpx = asperity::percentile(t_proxy, 50);
    std::printf("time (median wall): exact %.3f s, proxy %.3f s, speed-up %.2fx\n", te, tpx,
                te / tpx);
    const double ce = asperity::percentile(c_exact, 50), cp = asperity::percentile(c_proxy, 50);
    std::printf("time (median CPU):  exact %.3f s, proxy %.3f s, speed-up %.2fx\n", ce, cp,
                ce / cp);

    const Eigen::VectorXd& a = re.roughness;
    const Eigen::VectorXd& b = rp.roughness;
    const double max_r = a.maxCoeff();
    std::vector<double> rel(static_cast<size_t>(a.size()));
    for (Eigen::Index i = 0; i < a.size(); ++i)
      rel[static_cast<size_t>(i)] = max_r > 0 ? std::abs(b[i] - a[i]) / max_r : 0.0;
    std::sort(rel.begin(), rel.end());
    const double p99 = rel[static_cast<size_t>(0.99 * static_cast<double>(rel.size() - 1))];
    const auto ca = asperity::two_means({a.data(), static_cast<size_t>(a.size())});
    const auto cb = asperity::two_means({b.data(), static_cast<size_t>(b.size())});
    int64_t same = 0;
    for (size_t i = 0; i < ca.rough.size(); ++i) same += ca.rough[i] == cb.rough[i];
    std::printf(
        "deviation: r %.4f, |dR|/max R p99 %.4f max %.4f, classes agree %.2f %% (rough: exact "
        "%lld, proxy %lld)\n",
        pearson(a, b), p99, rel.back(),
        100.0 * static_cast<double>(same) / static_cast<double>(ca.rough.size()),
        static_cast<long long>(ca.rough_count), static_cast<long long>(cb.rough_count));
    std::printf("fields: r(kav) %.4f, r(kav_s) %.4f\n", pearson(re.kav, rp.kav),
                pearson(re.kav_smoothed, rp.kav_smoothed));
    std::printf(
        "ROW | %lld | %g | %.2f | %lld | %.3f | %.3f | %.2f | %.4f | %.4f | %.4f | %.2f |\n",
        static_cast<long long>(mesh.V.rows()), exact.scale, proxy.proxy.edge,
        static_cast<long long>(rp.proxy_vertices), te, tpx, te / tpx, pearson(a, b), p99,
        rel.back(), 100.0 * static_cast<double>(same) / static_cast<double>(ca.rough.size()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
