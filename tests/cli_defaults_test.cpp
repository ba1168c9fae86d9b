// The CLI's defaults are the library's: every "[default X" of a help text is the value of the
// options struct field the option sets (issue 9: no default typed twice).

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "asperity/applications/masking.h"
#include "asperity/applications/segmentation.h"
#include "asperity/applications/watermark.h"
#include "asperity/codec/codec.h"
#include "asperity/metrics/distance.h"
#include "asperity/metrics/msdm2.h"
#include "asperity/render/render.h"
#include "asperity/roughness/curvature.h"
#include "asperity/roughness/roughness.h"
#include "cli_runner.h"

namespace asperity {
namespace {

using test_support::run_cli;

std::string g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// The text after "[default " on the help line of `option` (up to ',', ']' or ' ').
std::string help_default(const std::string& command, const std::string& option) {
  const auto r = run_cli(command + " --help");
  EXPECT_EQ(r.code, 0) << r.out;
  const auto at = r.out.find("\n  " + option + " ");
  if (at == std::string::npos) return "<no " + option + " in " + command + " --help>";
  const auto d = r.out.find("[default ", at);
  if (d == std::string::npos) return "<no default>";
  const auto begin = d + 9;
  const auto end = r.out.find_first_of(",] ", begin);
  return r.out.substr(begin, end - begin);
}

TEST(CliDefaults, HelpShowsTheOptionsStructs) {
  const RoughnessOptions ro;
  EXPECT_EQ(help_default("roughness", "--scale"), g(ro.scale));
  EXPECT_EQ(help_default("roughness", "--iterations"), g(ro.smoothing.iterations));
  EXPECT_EQ(help_default("roughness", "--curvature-radius"), g(ro.curvature_radius));
  EXPECT_EQ(help_default("curvature", "--radius"), g(CurvatureOptions{}.radius));
  EXPECT_EQ(help_default("compare", "--scales"), g(Msdm2Options{}.scales));
  EXPECT_EQ(help_default("compare", "--samples"), g(SurfaceDistanceOptions{}.samples_per_vertex));
  EXPECT_EQ(help_default("mask-noise", "--seed"), g(static_cast<double>(MaskNoiseOptions{}.seed)));
  EXPECT_EQ(help_default("mask-noise", "--scale"), g(ro.scale));
  const SegmentationOptions so;
  EXPECT_EQ(help_default("segment", "--regions"), g(so.regions));
  EXPECT_EQ(help_default("segment", "--max-region"), g(so.max_region_vertices));
  EXPECT_EQ(help_default("watermark embed", "--strength"), g(WatermarkOptions{}.strength));
  const CodecOptions co;
  EXPECT_EQ(help_default("compress", "--bits"), g(co.bits));
  EXPECT_EQ(help_default("compress", "--rough-bits"), g(co.rough_bits));
  EXPECT_EQ(help_default("compress", "--beta"), g(co.mrf_beta));
  EXPECT_EQ(help_default("compress", "--scale"), g(co.scale));
  EXPECT_EQ(help_default("render", "--supersample"), g(RenderOptions{}.supersample));
  EXPECT_EQ(help_default("batch", "--scale"), g(ro.scale));
}

}  // namespace
}  // namespace asperity
