// Image<T>: the library's own planar raster type, [channels, height, width], row-major within a
// channel. Pixel (x, y) is column x, row y; its centre convention is stated in
// camera/pixel_convention.h. No third-party type crosses module boundaries.
#pragma once

#include "util/check.h"

#include <cstddef>
#include <vector>

namespace eogs::util {

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int channels, int height, int width, T fill = T{})
      : channels_(channels),
        height_(height),
        width_(width),
        data_(static_cast<std::size_t>(channels) * height * width, fill) {
    EOGS_CHECK(channels >= 0 && height >= 0 && width >= 0);
  }

  int channels() const { return channels_; }
  int height() const { return height_; }
  int width() const { return width_; }
  std::size_t plane_size() const { return static_cast<std::size_t>(height_) * width_; }
  bool empty() const { return data_.empty(); }

  T& at(int c, int y, int x) { return data_[Index(c, y, x)]; }
  const T& at(int c, int y, int x) const { return data_[Index(c, y, x)]; }

  T* plane(int c) { return data_.data() + static_cast<std::size_t>(c) * plane_size(); }
  const T* plane(int c) const { return data_.data() + static_cast<std::size_t>(c) * plane_size(); }

  std::vector<T>& data() { return data_; }
  const std::vector<T>& data() const { return data_; }

 private:
  std::size_t Index(int c, int y, int x) const {
    return (static_cast<std::size_t>(c) * height_ + y) * width_ + x;
  }

  int channels_ = 0;
  int height_ = 0;
  int width_ = 0;
  std::vector<T> data_;  // [channels, height, width]
};

using ImageF = Image<float>;

}  // namespace eogs::util
