// GDAL's terminal progress format on stderr: "0...10...20...30...40...50...60...70...80...90...100
// - done." (GDALTermProgress), so that QGIS and scripts can parse it.
#pragma once

#include "util/progress.h"

#include <cstdio>
#include <string>

namespace eogs::app {

class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool enabled) : enabled_(enabled) {}

  util::ProgressFn Callback() {
    return [this](double fraction, const std::string&) {
      Update(fraction);
      return true;
    };
  }

  void Update(double fraction) {
    if (!enabled_) return;
    const int target = static_cast<int>(std::min(1.0, std::max(0.0, fraction)) * 40.0 + 1e-9);
    while (printed_ < target) {
      ++printed_;
      if (printed_ % 4 == 0) {
        std::fprintf(stderr, "%d", printed_ / 4 * 10);
      } else {
        std::fputc('.', stderr);
      }
    }
    if (printed_ == 40 && !done_) {
      std::fputs(" - done.\n", stderr);
      done_ = true;
    }
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  int printed_ = -1;  // -1: nothing printed yet; the first update prints "0"
  bool done_ = false;
};

}  // namespace eogs::app
