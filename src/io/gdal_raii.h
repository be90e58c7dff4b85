// Internal to io (GDAL stays inside this module): RAII around GDAL handles and GDAL's error
// reporting. GDAL never prints from the library: every GDAL call that can fail runs under a
// ScopedGdalErrorCapture, and the captured text goes into the exception message.
#pragma once

#include <gdal_priv.h>

#include <memory>
#include <string>

namespace eogs::io {

struct GdalDatasetCloser {
  void operator()(GDALDataset* dataset) const {
    if (dataset != nullptr) GDALClose(GDALDataset::ToHandle(dataset));
  }
};
using DatasetPtr = std::unique_ptr<GDALDataset, GdalDatasetCloser>;

// While alive, GDAL errors and warnings are stored here instead of printed on stderr.
class ScopedGdalErrorCapture {
 public:
  ScopedGdalErrorCapture();
  ~ScopedGdalErrorCapture();
  ScopedGdalErrorCapture(const ScopedGdalErrorCapture&) = delete;
  ScopedGdalErrorCapture& operator=(const ScopedGdalErrorCapture&) = delete;

  // Last error (CE_Failure or worse) message, or "" when none.
  const std::string& last_error() const { return last_error_; }
  // All messages, one per line, warnings included.
  const std::string& all_messages() const { return all_messages_; }

 private:
  static void CPL_STDCALL Handler(CPLErr level, CPLErrorNum number, const char* message);
  std::string last_error_;
  std::string all_messages_;
};

// Opens a raster read-only. Throws InputError "io: cannot open '<path>' as a raster: <GDAL
// message>" when the file is missing, unreadable or not a raster.
DatasetPtr OpenRaster(const std::string& path);

}  // namespace eogs::io
