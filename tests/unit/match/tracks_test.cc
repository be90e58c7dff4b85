// Union-find tracks and the height-range percentiles on hand-made inputs.
#include "match/tracks.h"

#include "match/height_range.h"
#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

namespace eogs::match {
namespace {

TEST(BuildTracks, ChainsPairwiseMatchesIntoOneTrack) {
  // 0:1 <-> 1:2 <-> 2:0 form one three-view track; 0:0 <-> 1:0 a two-view one.
  const std::vector<PairMatches> pairs = {{0, 1, {{1, 2, 0.f}, {0, 0, 0.f}}},
                                          {1, 2, {{2, 0, 0.f}}}};
  const std::vector<Track> tracks = BuildTracks({3, 3, 3}, pairs);
  ASSERT_EQ(tracks.size(), 2u);
  ASSERT_EQ(tracks[0].size(), 2u);  // ordered by smallest node: (0, 0) first
  EXPECT_EQ(tracks[0][1].view, 1);
  EXPECT_EQ(tracks[0][1].feature, 0);
  ASSERT_EQ(tracks[1].size(), 3u);
  EXPECT_EQ(tracks[1][2].view, 2);
  EXPECT_EQ(tracks[1][2].feature, 0);
}

TEST(BuildTracks, DropsATrackWithTwoFeaturesOfOneView) {
  // 0:0 matches 1:0 and 1:1 (through view 2): inconsistent, dropped.
  const std::vector<PairMatches> pairs = {
      {0, 1, {{0, 0, 0.f}}}, {0, 2, {{0, 0, 0.f}}}, {1, 2, {{1, 0, 0.f}}}};
  EXPECT_TRUE(BuildTracks({1, 2, 1}, pairs).empty());
}

TEST(EstimateHeightRange, PercentilesPlusMargin) {
  std::vector<double> heights;
  for (int i = 0; i <= 100; ++i) heights.push_back(i);          // 0..100 m
  heights.push_back(std::numeric_limits<double>::quiet_NaN());  // ignored
  HeightRangeOptions options;
  options.low_percentile = 5;
  options.high_percentile = 95;
  options.bottom_margin_m = 0.5;
  options.top_margin_min_m = 2;
  options.top_margin_fraction = 0;
  HeightRangeEstimate range = EstimateHeightRange(heights, options);
  EXPECT_DOUBLE_EQ(range.low_percentile_m, 5.0);
  EXPECT_DOUBLE_EQ(range.high_percentile_m, 95.0);
  EXPECT_DOUBLE_EQ(range.min_m, 4.5);
  EXPECT_DOUBLE_EQ(range.max_m, 97.0);
  EXPECT_DOUBLE_EQ(range.top_margin_m, 2.0);
  EXPECT_EQ(range.num_points, 101);
  options.bottom_margin_m = -1;
  EXPECT_THROW(EstimateHeightRange(heights, options), ConfigError);
  options.bottom_margin_m = 0;
  options.top_margin_min_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(EstimateHeightRange(heights, options), ConfigError);
}

// Above, the margin grows to a fraction of the sampled relief (p99 - p1) when that is larger.
TEST(EstimateHeightRange, TheTopMarginGrowsWithTheSampledRelief) {
  std::vector<double> heights;
  for (int i = 0; i <= 100; ++i)
    heights.push_back(-20.0 + 0.2 * i);  // -20..0 m: p1 -19.8, p99 -0.2
  HeightRangeOptions options;            // 1 m below; above at least 8 m, fraction 0.75
  HeightRangeEstimate range = EstimateHeightRange(heights, options);
  EXPECT_NEAR(range.top_margin_m, 0.75 * 19.6, 1e-9);
  EXPECT_NEAR(range.max_m, -0.2 + 0.75 * 19.6, 1e-9);
  EXPECT_NEAR(range.min_m, -19.8 - 1.0, 1e-9);  // below: the fixed margin
  options.top_margin_fraction = 0.25;           // 4.9 m < 8 m: the least top margin wins
  range = EstimateHeightRange(heights, options);
  EXPECT_NEAR(range.max_m, -0.2 + 8.0, 1e-9);
  options.top_margin_fraction = -1;
  EXPECT_THROW(EstimateHeightRange(heights, options), ConfigError);
}

TEST(EstimateHeightRange, TooFewPointsNamesTheRemedy) {
  try {
    EstimateHeightRange({1.0, 2.0});
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_THAT(error.what(), testing::HasSubstr("--height-range"));
  }
}

TEST(HeightRangeOptions, RejectsInvertedPercentiles) {
  HeightRangeOptions options;
  options.low_percentile = 99;
  options.high_percentile = 1;
  EXPECT_THROW(options.Check(), ConfigError);
}

}  // namespace
}  // namespace eogs::match
