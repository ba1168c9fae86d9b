// `compress --target` (codec/codec_target.h): the chosen stream meets its target when
// decoded and measured here, a looser target never gives a larger stream, an unreachable
// target is an error naming the best reached; the bisection helper against a linear scan;
// the experiment's target mode writes its report, JSON and plots.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "asperity/codec/codec.h"
#include "asperity/codec/codec_target.h"
#include "asperity/core/errors.h"
#include "asperity/core/mesh.h"
#include "asperity/experiments/compression.h"
#include "asperity/metrics/msdm2.h"
#include "shapes.h"

namespace asperity {
namespace {

// Bumps on one half, fine noise everywhere: rough and smooth parts, as the codec tests use.
const TriMesh& test_mesh() {
  static const TriMesh mesh = [] {
    TriMesh m = shapes::geodesic_sphere(8, 1.0);
    shapes::displace(
        m, 0.05, shapes::bump_field(0.3, 7), [](const Eigen::Vector3d& p) { return p; },
        [](const Eigen::Vector3d& p) { return p.z() > 0; });
    shapes::jitter(m, 0.002, 3);
    return m;
  }();
  return mesh;
}

double largest_side(const TriMesh& mesh) {
  const Eigen::Vector3d extent = mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff();
  return extent.maxCoeff();
}

// The target's metric of `stream` against `mesh`, measured here: MSDM2 of the decoded mesh;
// the per-vertex errors from the decoded positions and the input vertex each one codes.
double measured(const TriMesh& mesh, const TargetSearch& s) {
  const TriMesh decoded = decode_mesh(s.stream);
  if (s.target.metric == TargetMetric::Msdm2) return compute_msdm2(mesh, decoded).value;
  const double L = largest_side(mesh);
  EXPECT_EQ(s.report.source_vertex.size(), static_cast<size_t>(decoded.V.rows()));
  double worst = 0, sum = 0;
  for (Eigen::Index i = 0; i < decoded.V.rows(); ++i) {
    const double e =
        (decoded.V.row(i) - mesh.V.row(s.report.source_vertex[static_cast<size_t>(i)])).norm() / L;
    worst = std::max(worst, e);
    sum += e * e;
  }
  return s.target.metric == TargetMetric::MaxError
             ? worst
             : std::sqrt(sum / static_cast<double>(decoded.V.rows()));
}

TEST(CompressTarget, ChosenStreamMeetsItsTargetWhenDecoded) {
  const TriMesh& mesh = test_mesh();
  for (const CompressionTarget t : {CompressionTarget{TargetMetric::Msdm2, 0.1},
                                    CompressionTarget{TargetMetric::MaxError, 1e-3},
                                    CompressionTarget{TargetMetric::Rms, 2e-4}}) {
    SCOPED_TRACE(target_text(t));
    const TargetSearch s = search_target(mesh, t);
    ASSERT_TRUE(s.reached());
    const double m = measured(mesh, s);
    EXPECT_LE(m, t.value);
    EXPECT_NEAR(m, s.candidates[static_cast<size_t>(s.chosen)].metric, 1e-12);
    EXPECT_EQ(static_cast<int64_t>(s.stream.size()),
              s.candidates[static_cast<size_t>(s.chosen)].bytes);
    // The stream is what encode_mesh makes of the chosen setting.
    EXPECT_EQ(encode_mesh(mesh, s.options), s.stream);
    // Static one bit coarser than the smallest static setting found misses the target
    // (measured here), so the bisection did not stop early.
    int static_bits = 99;
    for (const auto& c : s.candidates)
      if (c.meets && c.mode == QuantizationMode::Static)
        static_bits = std::min(static_bits, c.bits);
    ASSERT_LT(static_bits, 99);
    if (static_bits > 4) {
      TargetSearch coarser;
      coarser.target = t;
      CodecOptions o;
      o.bits = o.rough_bits = static_bits - 1;
      coarser.stream = encode_mesh(mesh, o, &coarser.report);
      EXPECT_GT(measured(mesh, coarser), t.value);
    }
    // Galloping from 11 then bisecting: a handful of static probes, fewer the nearer the
    // answer is to 11.
    const auto statics = std::count_if(s.candidates.begin(), s.candidates.end(), [](const auto& c) {
      return c.mode == QuantizationMode::Static;
    });
    EXPECT_LE(statics, 2 * std::ceil(std::log2(std::abs(static_bits - 11) + 2)) + 2);
    // No candidate is smaller than the chosen one and meets the target.
    for (const auto& c : s.candidates)
      if (c.meets) {
        EXPECT_GE(c.bytes, static_cast<int64_t>(s.stream.size())) << c.label;
      }
  }
}

TEST(CompressTarget, LooserTargetNeverGivesALargerStream) {
  const TriMesh& mesh = test_mesh();
  for (const TargetMetric metric : {TargetMetric::Msdm2, TargetMetric::MaxError}) {
    const std::vector<double> targets = metric == TargetMetric::Msdm2
                                            ? std::vector<double>{0.02, 0.05, 0.1, 0.2, 0.4}
                                            : std::vector<double>{1e-4, 3e-4, 1e-3, 3e-3, 1e-2};
    int64_t previous = -1;
    TargetCache cache;  // the settings the searches share are encoded once
    for (const double v : targets) {
      const TargetSearch s = search_target(mesh, {metric, v}, {}, &cache);
      ASSERT_TRUE(s.reached()) << v;
      const auto bytes = static_cast<int64_t>(s.stream.size());
      if (previous >= 0) {
        EXPECT_LE(bytes, previous) << target_text(s.target);
      }
      previous = bytes;
    }
  }
}

TEST(CompressTarget, UnreachableTargetNamesTheBestReached) {
  const TriMesh& mesh = test_mesh();
  const CompressionTarget t{TargetMetric::MaxError, 1e-9};  // below 20 bits' half step
  const TargetSearch s = search_target(mesh, t);
  EXPECT_FALSE(s.reached());
  EXPECT_TRUE(s.stream.empty());
  ASSERT_GE(s.best, 0);
  EXPECT_EQ(s.candidates[static_cast<size_t>(s.best)].label, "static 20");
  try {
    compress_to_target(mesh, t);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("max-error=1e-09 is unreachable"), std::string::npos) << msg;
    EXPECT_NE(msg.find("best reached is max-error="), std::string::npos) << msg;
    EXPECT_NE(msg.find("static 20"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
}

TEST(CompressTarget, ParseTarget) {
  const CompressionTarget a = parse_target("msdm2=0.05");
  EXPECT_EQ(a.metric, TargetMetric::Msdm2);
  EXPECT_EQ(a.value, 0.05);
  EXPECT_EQ(parse_target("max-error=1e-3").metric, TargetMetric::MaxError);
  EXPECT_EQ(parse_target("rms=0.5").value, 0.5);
  for (const char* bad : {"msdm2", "msdm2=", "msdm2=x", "msdm2=0", "msdm2=1", "msdm2=-0.1", "rms=2",
                          "psnr=40", "=0.1", "msdm2=0.1x", "msdm2=nan"})
    EXPECT_THROW(parse_target(bad), InvalidInput) << bad;
  EXPECT_EQ(experiments::parse_msdm2_targets("msdm2=0.1,0.2"), (std::vector<double>{0.1, 0.2}));
  for (const char* bad : {"rms=0.1", "msdm2=0.1,", "msdm2=0.1,,0.2", "0.1"})
    EXPECT_THROW(experiments::parse_msdm2_targets(bad), InvalidInput) << bad;
}

// Against a linear scan, for every threshold and every first probe; and the number of calls.
TEST(CompressTarget, SmallestPassingIsTheLinearScansAnswer) {
  const int lo = 4, hi = 20;
  for (int threshold = lo; threshold <= hi + 1; ++threshold)
    for (int first = lo - 2; first <= hi + 2; ++first) {
      int calls = 0;
      const int k = smallest_passing(lo, hi, first, [&](int x) {
        ++calls;
        EXPECT_GE(x, lo);
        EXPECT_LE(x, hi);
        return x >= threshold;
      });
      int expected = hi + 1;
      for (int x = lo; x <= hi; ++x)
        if (x >= threshold) {
          expected = x;
          break;
        }
      EXPECT_EQ(k, expected) << threshold << " " << first;
      // Galloping: about log2(d) probes to bracket an answer d away from the first probe,
      // as many to bisect the bracket.
      const int d = std::abs(expected - std::clamp(first, lo, hi));
      EXPECT_LE(calls, 2 * std::ceil(std::log2(d + 2)) + 2) << threshold << " " << first;
      EXPECT_LE(calls, 10) << threshold << " " << first;
    }
}

TEST(CompressTarget, ExperimentTargetModeWritesReportJsonAndPlots) {
  const experiments::ExperimentInput in =
      experiments::experiment_input(test_mesh(), "bumpy.off", "bumpy");
  experiments::CompressionOptions o;
  o.targets = {0.1, 0.3};
  o.draco = experiments::find_draco();  // Draco's side only when draco_encoder is installed
  const experiments::CompressionResult r = experiments::run_compression_experiment({in}, o);
  ASSERT_EQ(r.meshes.size(), 1u);
  const auto& m = r.meshes[0];
  EXPECT_TRUE(m.variants.empty());  // the sweep is not run
  ASSERT_EQ(m.targets.size(), 2u);
  for (const auto& t : m.targets) {
    ASSERT_TRUE(t.asperity.reached()) << t.target;
    EXPECT_LE(compute_msdm2(in.mesh, decode_mesh(t.asperity.stream)).value, t.target);
    if (!o.draco.available()) continue;
    ASSERT_GT(t.chosen_qp, 0);
    // Draco's choice meets the target and one -qp less (when tried) misses it.
    for (const auto& p : t.draco) {
      if (p.qp == t.chosen_qp) {
        EXPECT_LE(p.msdm2, t.target);
      }
      if (p.qp == t.chosen_qp - 1) {
        EXPECT_GT(p.msdm2, t.target);
      }
    }
  }
  // The looser target never needs more bytes, on either side.
  EXPECT_LE(m.targets[1].asperity.stream.size(), m.targets[0].asperity.stream.size());
  if (o.draco.available()) {
    EXPECT_LE(m.targets[1].chosen_qp, m.targets[0].chosen_qp);
  }

  const experiments::Report files = experiments::compression_report(r);
  std::string md, json;
  int svgs = 0;
  for (const auto& f : files) {
    if (f.name == "report.md") md = f.text;
    if (f.name == "results.json") json = f.text;
    if (f.name.size() > 4 && f.name.substr(f.name.size() - 4) == ".svg") {
      ++svgs;
      EXPECT_EQ(f.text.rfind("<svg", 0), 0u) << f.name;
    }
  }
  EXPECT_NE(md.find("## MSDM2 <= 0.1"), std::string::npos) << md;
  EXPECT_NE(md.find("## MSDM2 <= 0.3"), std::string::npos);
  EXPECT_NE(md.find("| bumpy |"), std::string::npos);
  for (const char* key : {"\"msdm2=0.1\"", "\"msdm2=0.3\"", "\"chosen\"", "\"candidates\"",
                          "\"static_11\"", "\"qp11_verdict\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_EQ(svgs, 2);  // one bar chart per target
}

}  // namespace
}  // namespace asperity
