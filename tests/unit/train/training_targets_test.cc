#include "train/training_targets.h"

#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace eogs::train {
namespace {

using ::testing::HasSubstr;

util::ImageF Rgb(float r, float g, float b) {
  util::ImageF img(3, 2, 2);
  for (int i = 0; i < 4; ++i) {
    img.plane(0)[i] = r;
    img.plane(1)[i] = g;
    img.plane(2)[i] = b;
  }
  return img;
}

TEST(MakeTrainingTargets, RgbEightBitDividesBy255) {
  TrainOptions o;
  TargetScaling s;
  const auto t = MakeTrainingTargets({Rgb(255, 51, 0)}, {"v"}, 8, o, &s);
  EXPECT_EQ(s.rule, "divide_by_255");
  EXPECT_FLOAT_EQ(t[0].at(0, 0, 0), 1.0f);
  EXPECT_FLOAT_EQ(t[0].at(1, 1, 1), 0.2f);
  EXPECT_FLOAT_EQ(t[0].at(2, 0, 1), 0.0f);
}

TEST(MakeTrainingTargets, ThreePanRepeatsThePanEquivalent) {
  TrainOptions o;
  o.mode = "3pan";
  TargetScaling s;
  // The default PAN-equivalent is the band mean.
  const auto m = MakeTrainingTargets({Rgb(255, 51, 0)}, {"v"}, 8, o, &s);
  ASSERT_EQ(m[0].channels(), 3);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[0].at(c, 1, 1), 0.4f, 1e-6);
  EXPECT_EQ(s.pan_formula, "mean");
  o.pan_from_rgb = "wv3_mix";
  const auto t = MakeTrainingTargets({Rgb(127.5f, 127.5f, 127.5f)}, {"v"}, 8, o, &s);
  const float expected = 0.5f * (0.438469f + 1.1331377f - 0.6794343f) + 0.0016913427f;
  ASSERT_EQ(t[0].channels(), 3);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(t[0].at(c, 0, 0), expected, 1e-6);
  EXPECT_EQ(s.pan_formula, "wv3_mix");
  o.mode = "pan1";
  o.pan_from_rgb = "mean";
  const auto p = MakeTrainingTargets({Rgb(255, 0, 0)}, {"v"}, 8, o, &s);
  ASSERT_EQ(p[0].channels(), 1);
  EXPECT_NEAR(p[0].at(0, 1, 1), 1.0f / 3, 1e-6);
}

// pan_from_rgb = bands: a 3-band input keeps its bands in 3pan (the same targets as rgb), a
// PAN input is still repeated, and pan1 refuses a 3-band input.
TEST(MakeTrainingTargets, ThreePanWithBandsKeepsTheBandsAndRepeatsAPan) {
  TrainOptions o;
  o.mode = "3pan";
  o.pan_from_rgb = "bands";
  TargetScaling s;
  const auto t = MakeTrainingTargets({Rgb(255, 51, 0)}, {"v"}, 8, o, &s);
  ASSERT_EQ(t[0].channels(), 3);
  EXPECT_FLOAT_EQ(t[0].at(0, 0, 0), 1.0f);
  EXPECT_FLOAT_EQ(t[0].at(1, 1, 1), 0.2f);
  EXPECT_FLOAT_EQ(t[0].at(2, 0, 1), 0.0f);
  EXPECT_EQ(s.pan_formula, "bands");
  util::ImageF pan(1, 1, 2);
  pan.data() = {102, 204};
  const auto p = MakeTrainingTargets({pan}, {"p"}, 8, o, &s);
  ASSERT_EQ(p[0].channels(), 3);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(p[0].at(c, 0, 1), 0.8f);
  EXPECT_EQ(s.pan_formula, "");
  o.mode = "pan1";
  try {
    MakeTrainingTargets({Rgb(1, 2, 3)}, {"rgb_view"}, 8, o, &s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'rgb_view' has 3 bands"));
    EXPECT_THAT(e.what(), HasSubstr("train.pan_from_rgb=bands"));
  }
}

TEST(MakeTrainingTargets, SixteenBitPercentileStretchSharedByViews) {
  TrainOptions o;
  o.mode = "pan1";
  o.stretch_low_percentile = 0;
  o.stretch_high_percentile = 100;
  util::ImageF a(1, 1, 2), b(1, 1, 2);
  a.data() = {100, 300};
  b.data() = {500, 200};
  TargetScaling s;
  const auto t = MakeTrainingTargets({a, b}, {"a", "b"}, 11, o, &s);
  EXPECT_EQ(s.rule, "percentile_stretch");
  EXPECT_EQ(s.dn_low, 100);
  EXPECT_EQ(s.dn_high, 500);
  EXPECT_FLOAT_EQ(t[0].data()[1], 0.5f);
  EXPECT_FLOAT_EQ(t[1].data()[0], 1.0f);
}

// target_gain scales the targets after the DN scaling, and the recorded DN mapped to 1 moves
// with it (dn_low stays).
TEST(MakeTrainingTargets, TargetGainDarkensTheTargetsAndMovesTheWhitePoint) {
  TrainOptions o;
  o.target_gain = 0.4;
  TargetScaling s;
  const auto t = MakeTrainingTargets({Rgb(255, 51, 0)}, {"v"}, 8, o, &s);
  EXPECT_FLOAT_EQ(t[0].at(0, 0, 0), 0.4f);
  EXPECT_FLOAT_EQ(t[0].at(1, 1, 1), 0.08f);
  EXPECT_FLOAT_EQ(t[0].at(2, 0, 1), 0.0f);
  EXPECT_DOUBLE_EQ(s.dn_low, 0);
  EXPECT_DOUBLE_EQ(s.dn_high, 255 / 0.4);
  o.mode = "pan1";
  o.stretch_low_percentile = 0;
  o.stretch_high_percentile = 100;
  util::ImageF a(1, 1, 2);
  a.data() = {100, 500};
  const auto p = MakeTrainingTargets({a}, {"a"}, 11, o, &s);
  EXPECT_DOUBLE_EQ(s.dn_low, 100);
  EXPECT_DOUBLE_EQ(s.dn_high, 100 + 400 / 0.4);
  EXPECT_FLOAT_EQ(p[0].data()[0], 0.0f);
  EXPECT_FLOAT_EQ(p[0].data()[1], 0.4f);
}

TEST(MakeTrainingTargets, RgbModeNeedsThreeBands) {
  TrainOptions o;
  TargetScaling s;
  try {
    MakeTrainingTargets({util::ImageF(1, 2, 2)}, {"pan_view"}, 8, o, &s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'pan_view' has 1 bands"));
    EXPECT_THAT(e.what(), HasSubstr("train.mode=rgb"));
  }
}

}  // namespace
}  // namespace eogs::train
