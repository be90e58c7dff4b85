#include "match/features.h"

#include "util/check.h"
#include "util/error.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <algorithm>
#include <cmath>

namespace eogs::match {
namespace {

// Band mean of `image` stretched to 0..255 between two percentiles; non-finite pixels become 0.
cv::Mat GreyByte(const util::ImageF& image, const FeatureOptions& options) {
  const int height = image.height();
  const int width = image.width();
  std::vector<float> mean(image.plane_size(), 0.0f);
  for (int c = 0; c < image.channels(); ++c) {
    const float* plane = image.plane(c);
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += plane[i];
  }
  const float inverse_channels = 1.0f / static_cast<float>(image.channels());
  std::vector<float> finite;
  finite.reserve(mean.size());
  for (float& value : mean) {
    value *= inverse_channels;
    if (std::isfinite(value)) finite.push_back(value);
  }
  cv::Mat grey(height, width, CV_8UC1, cv::Scalar(0));
  if (finite.empty()) return grey;
  const auto percentile = [&finite](double p) {
    const auto k = static_cast<std::size_t>(std::lround(p / 100.0 * (finite.size() - 1)));
    std::nth_element(finite.begin(), finite.begin() + k, finite.end());
    return finite[k];
  };
  const float low = percentile(options.stretch_low_percentile);
  const float high = percentile(options.stretch_high_percentile);
  const float gain = high > low ? 255.0f / (high - low) : 0.0f;
  for (int y = 0; y < height; ++y) {
    auto* row = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) {
      const float value = mean[static_cast<std::size_t>(y) * width + x];
      if (!std::isfinite(value)) continue;
      row[x] = cv::saturate_cast<std::uint8_t>((value - low) * gain);
    }
  }
  return grey;
}

cv::Ptr<cv::Feature2D> MakeDetector(const FeatureOptions& options) {
  switch (options.type) {
    case FeatureType::kSift:
      return cv::SIFT::create(options.max_features);
    case FeatureType::kAkaze:
      // Lower threshold than OpenCV's default (0.001): satellite crops are low-contrast.
      return cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, 0.0005f);
    case FeatureType::kOrb:
      return cv::ORB::create(options.max_features);
  }
  return nullptr;
}

}  // namespace

std::string FeatureTypeName(FeatureType type) {
  switch (type) {
    case FeatureType::kSift:
      return "sift";
    case FeatureType::kAkaze:
      return "akaze";
    case FeatureType::kOrb:
      return "orb";
  }
  return "?";
}

FeatureType ParseFeatureType(const std::string& name) {
  for (FeatureType type : {FeatureType::kSift, FeatureType::kAkaze, FeatureType::kOrb}) {
    if (FeatureTypeName(type) == name) return type;
  }
  throw ConfigError(
      "match: unknown feature type; expected sift, akaze or orb (match.feature_type=" + name + ")");
}

void FeatureOptions::Check() const {
  if (max_features < 16) {
    throw ConfigError("match: 'match.max_features' must be >= 16, got " +
                      std::to_string(max_features));
  }
  if (!(stretch_low_percentile >= 0 && stretch_low_percentile < stretch_high_percentile &&
        stretch_high_percentile <= 100)) {
    throw ConfigError(
        "match: stretch percentiles must satisfy 0 <= low < high <= 100 "
        "(match.stretch_low_percentile=" +
        std::to_string(stretch_low_percentile) +
        ", match.stretch_high_percentile=" + std::to_string(stretch_high_percentile) + ")");
  }
}

ViewFeatures DetectFeatures(const util::ImageF& image, const FeatureOptions& options) {
  options.Check();
  if (image.empty()) throw InputError("match: cannot detect features in an empty image");
  const cv::Mat grey = GreyByte(image, options);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  MakeDetector(options)->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
  // AKAZE has no count limit of its own: keep the strongest responses.
  if (static_cast<int>(keypoints.size()) > options.max_features) {
    std::vector<int> order(keypoints.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(), [&keypoints](int a, int b) {
      return keypoints[a].response > keypoints[b].response;
    });
    order.resize(options.max_features);
    std::sort(order.begin(), order.end());
    std::vector<cv::KeyPoint> kept_keypoints;
    cv::Mat kept_descriptors(static_cast<int>(order.size()), descriptors.cols, descriptors.type());
    for (std::size_t i = 0; i < order.size(); ++i) {
      kept_keypoints.push_back(keypoints[order[i]]);
      descriptors.row(order[i]).copyTo(kept_descriptors.row(static_cast<int>(i)));
    }
    keypoints = std::move(kept_keypoints);
    descriptors = kept_descriptors;
  }
  ViewFeatures features;
  features.type = options.type;
  features.descriptor_size = descriptors.cols;
  features.keypoints_px.reserve(keypoints.size());
  for (const cv::KeyPoint& keypoint : keypoints) {
    features.keypoints_px.emplace_back(keypoint.pt.x, keypoint.pt.y);
  }
  if (descriptors.empty()) return features;
  if (options.type == FeatureType::kSift) {
    EOGS_CHECK(descriptors.type() == CV_32F);
    features.descriptors.resize(descriptors.total());
    for (int i = 0; i < descriptors.rows; ++i) {
      std::copy_n(descriptors.ptr<float>(i),
                  descriptors.cols,
                  features.descriptors.data() + static_cast<std::size_t>(i) * descriptors.cols);
    }
  } else {
    EOGS_CHECK(descriptors.type() == CV_8U);
    features.binary.resize(descriptors.total());
    for (int i = 0; i < descriptors.rows; ++i) {
      std::copy_n(descriptors.ptr<std::uint8_t>(i),
                  descriptors.cols,
                  features.binary.data() + static_cast<std::size_t>(i) * descriptors.cols);
    }
  }
  return features;
}

}  // namespace eogs::match
