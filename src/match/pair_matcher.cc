#include "match/pair_matcher.h"

#include "util/check.h"
#include "util/error.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

namespace eogs::match {
namespace {

// A cv::Mat header over the descriptors (no copy; OpenCV only reads it).
cv::Mat DescriptorMat(const ViewFeatures& features) {
  if (features.type == FeatureType::kSift) {
    return cv::Mat(features.size(),
                   features.descriptor_size,
                   CV_32F,
                   const_cast<float*>(features.descriptors.data()));
  }
  return cv::Mat(features.size(),
                 features.descriptor_size,
                 CV_8U,
                 const_cast<std::uint8_t*>(features.binary.data()));
}

cv::Ptr<cv::DescriptorMatcher> MakeMatcher(FeatureType type, bool approximate) {
  if (type == FeatureType::kSift) {
    if (approximate) {
      return cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                                                cv::makePtr<cv::flann::SearchParams>(64));
    }
    return cv::BFMatcher::create(cv::NORM_L2);
  }
  return cv::BFMatcher::create(cv::NORM_HAMMING);
}

// For each query row, the index of its best train row when it passes the ratio test, else -1.
std::vector<int> RatioMatches(const cv::Mat& query,
                              const cv::Mat& train,
                              const PairMatchOptions& options,
                              FeatureType type,
                              std::vector<float>* distances) {
  std::vector<std::vector<cv::DMatch>> knn;
  MakeMatcher(type, options.approximate)->knnMatch(query, train, knn, 2);
  std::vector<int> best(static_cast<std::size_t>(query.rows), -1);
  distances->assign(best.size(), 0.0f);
  for (const std::vector<cv::DMatch>& candidates : knn) {
    if (candidates.empty()) continue;
    const cv::DMatch& first = candidates[0];
    if (options.ratio < 1.0 && candidates.size() >= 2 &&
        !(first.distance < options.ratio * candidates[1].distance)) {
      continue;
    }
    best[first.queryIdx] = first.trainIdx;
    (*distances)[first.queryIdx] = first.distance;
  }
  return best;
}

}  // namespace

void PairMatchOptions::Check() const {
  if (!(ratio > 0 && ratio <= 1)) {
    throw ConfigError("match: 'match.ratio' must be in (0, 1], got " + std::to_string(ratio));
  }
}

std::vector<FeatureMatch> MatchFeatures(const ViewFeatures& a,
                                        const ViewFeatures& b,
                                        const PairMatchOptions& options) {
  options.Check();
  EOGS_CHECK(a.type == b.type) << "views described with different feature types";
  std::vector<FeatureMatch> matches;
  if (a.size() < 2 || b.size() < 2) return matches;
  const cv::Mat descriptors_a = DescriptorMat(a);
  const cv::Mat descriptors_b = DescriptorMat(b);
  std::vector<float> distances_ab;
  std::vector<float> distances_ba;
  const std::vector<int> best_ab =
      RatioMatches(descriptors_a, descriptors_b, options, a.type, &distances_ab);
  std::vector<int> best_ba;
  if (options.mutual) {
    // The reverse search needs no ratio test: only the identity of the best neighbour matters.
    PairMatchOptions reverse = options;
    reverse.ratio = 1.0;
    best_ba = RatioMatches(descriptors_b, descriptors_a, reverse, a.type, &distances_ba);
  }
  for (int i = 0; i < static_cast<int>(best_ab.size()); ++i) {
    const int j = best_ab[i];
    if (j < 0) continue;
    if (options.mutual && best_ba[j] != i) continue;
    matches.push_back({i, j, distances_ab[i]});
  }
  return matches;
}

}  // namespace eogs::match
