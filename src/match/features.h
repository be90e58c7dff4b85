// Local image features for tie points: keypoints in RPC pixel coordinates (integer = pixel
// centre, camera/pixel_convention.h; OpenCV's keypoint convention is the same) and their
// descriptors, detected on a grey 8-bit rendition of the image.
#pragma once

#include "util/image.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace eogs::match {

enum class FeatureType {
  kSift,   // OpenCV SIFT, 128 float descriptors (L2)
  kAkaze,  // OpenCV AKAZE (MLDB), 61-byte binary descriptors (Hamming)
  kOrb,    // OpenCV ORB, 32-byte binary descriptors (Hamming)
};

// "sift", "akaze", "orb"; ParseFeatureType throws ConfigError naming 'match.feature_type'.
std::string FeatureTypeName(FeatureType type);
FeatureType ParseFeatureType(const std::string& name);

struct FeatureOptions {
  FeatureType type =
      FeatureType::kSift;   // SIFT: most verified matches on JAX_068 (see tie_points.h)
  int max_features = 3000;  // strongest responses kept per image; >= 16
  // Grey values are stretched linearly from this low/high percentile of the band mean to 0..255
  // before detection, so 8-, 11- and 16-bit images behave alike; 0 <= low < high <= 100.
  double stretch_low_percentile = 0.5;
  double stretch_high_percentile = 99.5;

  // Throws ConfigError naming the field.
  void Check() const;
};

struct ViewFeatures {
  std::vector<Eigen::Vector2d> keypoints_px;  // [N] (col, row), RPC pixel convention
  FeatureType type = FeatureType::kSift;
  int descriptor_size = 0;           // floats per descriptor (SIFT) or bytes (binary types)
  std::vector<float> descriptors;    // [N, descriptor_size] when type == kSift
  std::vector<std::uint8_t> binary;  // [N, descriptor_size] for binary types

  int size() const { return static_cast<int>(keypoints_px.size()); }
};

// Detects and describes features of `image` ([C, H, W], any value range; the band mean is used).
// Throws ConfigError for bad options, InputError for an empty image.
ViewFeatures DetectFeatures(const util::ImageF& image, const FeatureOptions& options = {});

}  // namespace eogs::match
