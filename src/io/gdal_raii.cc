#include "io/gdal_raii.h"

#include "util/error.h"

#include <cpl_error.h>

#include <filesystem>

namespace eogs::io {

ScopedGdalErrorCapture::ScopedGdalErrorCapture() {
  CPLPushErrorHandlerEx(&ScopedGdalErrorCapture::Handler, this);
  CPLErrorReset();
}

ScopedGdalErrorCapture::~ScopedGdalErrorCapture() { CPLPopErrorHandler(); }

void CPL_STDCALL ScopedGdalErrorCapture::Handler(CPLErr level, CPLErrorNum, const char* message) {
  auto* self = static_cast<ScopedGdalErrorCapture*>(CPLGetErrorHandlerUserData());
  if (self == nullptr || message == nullptr) return;
  if (!self->all_messages_.empty()) self->all_messages_ += "\n";
  self->all_messages_ += message;
  if (level >= CE_Failure) self->last_error_ = message;
}

DatasetPtr OpenRaster(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    throw InputError("io: cannot open '" + path + "': no such file");
  }
  ScopedGdalErrorCapture capture;
  DatasetPtr dataset(GDALDataset::FromHandle(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
  if (!dataset) {
    const std::string why =
        capture.last_error().empty() ? "not a raster GDAL can read" : capture.last_error();
    throw InputError("io: cannot open '" + path + "' as a raster: " + why);
  }
  if (dataset->GetRasterCount() == 0) {
    throw InputError("io: '" + path + "' has no raster band; expected an image");
  }
  return dataset;
}

}  // namespace eogs::io
