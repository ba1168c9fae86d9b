#include "asperity/applications/masking.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "asperity/core/errors.h"
#include "asperity/roughness/roughness.h"
#include "shapes.h"

namespace asperity {
namespace {

TEST(TwoMeans, SplitsTwoClearGroups) {
  const std::vector<double> v = {0.1, 0.0, 0.2, 5.0, 5.5, 0.05, 6.0};
  const TwoClasses c = two_means(v);
  EXPECT_EQ(c.rough, (std::vector<uint8_t>{0, 0, 0, 1, 1, 0, 1}));
  EXPECT_EQ(c.rough_count, 3);
  EXPECT_NEAR(c.smooth_centre, 0.0875, 1e-12);
  EXPECT_NEAR(c.rough_centre, 5.5, 1e-12);
  const TwoClasses flat = two_means(std::vector<double>(4, 2.0));
  EXPECT_EQ(flat.rough_count, 0);
}

class MaskNoise : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = shapes::geodesic_sphere(20, 0.5);
    shapes::displace(
        mesh_, 0.004, shapes::bump_field(0.05, 2),
        [](const Eigen::Vector3d& p) { return p.normalized(); },
        [](const Eigen::Vector3d& p) { return p.z() > 0.1; });
    RoughnessOptions o;
    o.scale = 0.05;
    const Roughness r = compute_roughness(mesh_, o);
    roughness_.assign(r.roughness.data(), r.roughness.data() + r.roughness.size());
  }
  TriMesh mesh_;
  std::vector<double> roughness_;
};

// The requested RMS is met (to rounding), only the chosen class moves, and the two versions of
// the corpus have equal RMS although their classes differ in size.
TEST_F(MaskNoise, HitsRmsAndNoisesOnlyTheChosenClass) {
  for (const NoiseClass target : {NoiseClass::Rough, NoiseClass::Smooth}) {
    const MaskNoiseResult r = mask_noise(mesh_, roughness_, {.target = target, .rms = 0.002});
    EXPECT_NEAR(r.achieved_rms, 0.002, 0.002 * 1e-9);
    const uint8_t wanted = target == NoiseClass::Rough ? 1 : 0;
    const double L = bounding_box(mesh_).max_side();
    int64_t moved = 0;
    for (Eigen::Index v = 0; v < mesh_.V.rows(); ++v) {
      const bool in_class = r.classes.rough[v] == wanted;
      const double d = (r.V.row(v) - mesh_.V.row(v)).cwiseAbs().maxCoeff();
      if (!in_class) {
        EXPECT_EQ(d, 0.0);
      }
      EXPECT_LE(d, r.amplitude * L * (1 + 1e-12));
      moved += d > 0;
    }
    EXPECT_EQ(moved, r.noised_vertices);
    // The amplitude follows a = RMS / sqrt(f) up to the sampling fluctuation.
    const double f = static_cast<double>(r.noised_vertices) / static_cast<double>(mesh_.V.rows());
    EXPECT_NEAR(r.amplitude, 0.002 / std::sqrt(f), 0.05 * r.amplitude);
  }
  const auto rough = mask_noise(mesh_, roughness_, {.target = NoiseClass::Rough});
  EXPECT_GT(rough.classes.rough_count, 0);
  EXPECT_LT(rough.classes.rough_count, mesh_.V.rows());
}

TEST_F(MaskNoise, DeterministicPerSeed) {
  const auto a = mask_noise(mesh_, roughness_, {.seed = 7});
  const auto b = mask_noise(mesh_, roughness_, {.seed = 7});
  const auto c = mask_noise(mesh_, roughness_, {.seed = 8});
  EXPECT_EQ(a.V, b.V);
  EXPECT_NE(a.V, c.V);
}

TEST_F(MaskNoise, RefusesBadInput) {
  EXPECT_THROW(mask_noise(mesh_, std::vector<double>(3, 0.0)), InvalidInput);
  EXPECT_THROW(mask_noise(mesh_, roughness_, {.rms = 0}), InvalidInput);
  const std::vector<double> flat(mesh_.V.rows(), 1.0);
  EXPECT_THROW(mask_noise(mesh_, flat, {.target = NoiseClass::Rough}), InvalidInput);
}

}  // namespace
}  // namespace asperity
