#include "train/view_consistency.h"

#include "gradient_check.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::train {
namespace {

using testing::ExpectGradientMatches;
using testing::RandomValues;
using ImageD = util::Image<double>;

TEST(PerturbedCamera, ShearsByAltitude) {
  camera::AffineCamera cam;
  cam.A << 1, 0, 0, 0, 1, 0, 0, 0, 100;  // a = 100·z
  cam.width = 10;
  cam.height = 10;
  const camera::AffineCamera p = PerturbedCamera(cam, 0.01, -0.02);
  const Eigen::Vector3d x(0.1, 0.2, 0.05);  // a = 5 m
  const Eigen::Vector3d uva = p.Project(x);
  EXPECT_NEAR(uva[0], 0.1 + 0.01 * 5, 1e-12);
  EXPECT_NEAR(uva[1], 0.2 - 0.02 * 5, 1e-12);
  EXPECT_NEAR(uva[2], 5, 1e-12);
}

TEST(ViewConsistencyLoss, ZeroPerturbationOfIdenticalRendersIsZero) {
  ImageD raw(3, 6, 6), alt(1, 6, 6);
  raw.data() = RandomValues(raw.data().size(), 0, 1, 1);
  alt.data() = RandomValues(alt.data().size(), 0, 5, 2);
  ViewConsistencyOptions o;
  const ViewConsistencyValue v = ViewConsistencyLoss(raw, alt, raw, alt, o);
  EXPECT_EQ(v.num_valid, 36);
  EXPECT_NEAR(v.altitude_m, 0, 1e-12);
  EXPECT_NEAR(v.colour, 0, 1e-12);
}

TEST(ViewConsistencyLoss, MaskDropsOccludedAndOutOfFramePixels) {
  ImageD raw(1, 4, 4, 0.5), alt(1, 4, 4, 1.0), palt(1, 4, 4, 1.0);
  palt.at(0, 2, 2) = 3.0;  // occluder in the perturbed view: |Δa| ≥ 0.3 there
  ViewConsistencyOptions o;
  const ViewConsistencyValue v = ViewConsistencyLoss(raw, alt, raw, palt, o);
  EXPECT_EQ(v.num_valid, 15);
  // A shear of one full frame (δ·a = 2) pushes every pixel out of frame.
  o.delta_u = 2.0;
  EXPECT_EQ(ViewConsistencyLoss(raw, alt, raw, palt, o).num_valid, 0);
}

// Analytic gradients of weight_altitude·l_ec + weight_colour·l_cc against finite differences,
// for every input, with a perturbed render of any raster size.
void ExpectGradientsMatch(const ImageD& raw_in,
                          const ImageD& alt_in,
                          const ImageD& praw_in,
                          const ImageD& palt_in) {
  ImageD raw = raw_in, alt = alt_in, praw = praw_in, palt = palt_in;
  ViewConsistencyOptions o;
  o.delta_u = 0.05;
  o.delta_v = -0.04;
  const auto loss = [&] {
    const ViewConsistencyValue v = ViewConsistencyLoss(raw, alt, praw, palt, o);
    return o.weight_altitude * v.altitude_m + o.weight_colour * v.colour;
  };
  ImageD g_raw(raw.channels(), raw.height(), raw.width());
  ImageD g_alt(1, alt.height(), alt.width());
  ImageD g_praw(praw.channels(), praw.height(), praw.width());
  ImageD g_palt(1, palt.height(), palt.width());
  const ViewConsistencyValue v =
      ViewConsistencyLoss(raw, alt, praw, palt, o, {&g_raw, &g_alt, &g_praw, &g_palt});
  EXPECT_GT(v.num_valid, 20);
  ExpectGradientMatches(&raw.data(), g_raw.data(), loss, 1e-6, 1e-6, "raw");
  ExpectGradientMatches(&alt.data(), g_alt.data(), loss, 1e-6, 1e-6, "altitude");
  ExpectGradientMatches(&praw.data(), g_praw.data(), loss, 1e-6, 1e-6, "perturbed raw");
  ExpectGradientMatches(&palt.data(), g_palt.data(), loss, 1e-6, 1e-6, "perturbed altitude");
}

TEST(ViewConsistencyLoss, GradientsMatchFiniteDifferences) {
  const int w = 8, h = 7, d = 3;
  ImageD raw(d, h, w), alt(1, h, w), praw(d, h, w), palt(1, h, w);
  raw.data() = RandomValues(raw.data().size(), 0, 1, 3);
  praw.data() = RandomValues(praw.data().size(), 0, 1, 4);
  alt.data() = RandomValues(alt.data().size(), 1.0, 2.0, 5);
  palt.data() = alt.data();
  const std::vector<double> noise = RandomValues(alt.data().size(), -0.15, 0.15, 6);
  for (std::size_t i = 0; i < noise.size(); ++i) palt.data()[i] += noise[i];
  ExpectGradientsMatch(raw, alt, praw, palt);
}

// consistency_render_scale < 1: a coarser perturbed raster over the same normalised square.
TEST(ViewConsistencyLoss, CoarserPerturbedRasterGradientsMatchFiniteDifferences) {
  const int w = 8, h = 7, d = 3, pw = 5, ph = 4;
  ImageD raw(d, h, w), alt(1, h, w), praw(d, ph, pw), palt(1, ph, pw);
  raw.data() = RandomValues(raw.data().size(), 0, 1, 13);
  praw.data() = RandomValues(praw.data().size(), 0, 1, 14);
  alt.data() = RandomValues(alt.data().size(), 1.0, 1.2, 15);
  palt.data() = RandomValues(palt.data().size(), 1.0, 1.2, 16);
  ExpectGradientsMatch(raw, alt, praw, palt);
}

}  // namespace
}  // namespace eogs::train
