#include "camera/local_frame.h"

#include "util/error.h"

#include <GeographicLib/UTMUPS.hpp>
#include <proj.h>

#include <cmath>
#include <mutex>
#include <sstream>

namespace eogs::camera {

UtmZone UtmZoneOf(double lon_deg, double lat_deg) {
  if (!std::isfinite(lon_deg) || !std::isfinite(lat_deg) || std::abs(lat_deg) > 90.0) {
    std::ostringstream message;
    message << "camera: cannot choose a UTM zone; expected a finite longitude and a latitude in "
               "[-90, 90] (lon_deg="
            << lon_deg << ", lat_deg=" << lat_deg << ")";
    throw InputError(message.str());
  }
  const int zone = GeographicLib::UTMUPS::StandardZone(lat_deg, lon_deg);
  if (zone == GeographicLib::UTMUPS::UPS) {
    std::ostringstream message;
    message << "camera: the scene lies in a polar region where UTM is not defined; expected a "
               "latitude in [-80, 84) (lat_deg="
            << lat_deg << ")";
    throw InputError(message.str());
  }
  return UtmZone{zone, lat_deg >= 0.0};
}

struct UtmProjection::Impl {
  PJ_CONTEXT* context = nullptr;
  PJ* transform = nullptr;   // normalised axis order: (lon, lat) <-> (easting, northing)
  mutable std::mutex mutex;  // a PJ and its context must not be used concurrently

  ~Impl() {
    if (transform != nullptr) proj_destroy(transform);
    if (context != nullptr) proj_context_destroy(context);
  }

  void Transform(PJ_DIRECTION direction, Eigen::Matrix2Xd* points) const;
};

void UtmProjection::Impl::Transform(PJ_DIRECTION direction, Eigen::Matrix2Xd* points) const {
  const std::size_t n = static_cast<std::size_t>(points->cols());
  if (n == 0) return;
  const std::size_t stride = 2 * sizeof(double);
  std::lock_guard<std::mutex> lock(mutex);
  proj_errno_reset(transform);
  proj_trans_generic(transform,
                     direction,
                     points->data(),
                     stride,
                     n,
                     points->data() + 1,
                     stride,
                     n,
                     nullptr,
                     0,
                     0,
                     nullptr,
                     0,
                     0);
  const int error = proj_errno(transform);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = (*points)(0, static_cast<Eigen::Index>(i));
    const double y = (*points)(1, static_cast<Eigen::Index>(i));
    if (error != 0 || !std::isfinite(x) || !std::isfinite(y)) {
      std::ostringstream message;
      message << "camera: PROJ failed to transform a point between WGS 84 and UTM: "
              << proj_context_errno_string(context, error) << " (point " << i << ")";
      throw NumericError(message.str());
    }
  }
}

UtmProjection::UtmProjection(UtmZone zone) : zone_(zone), impl_(std::make_unique<Impl>()) {
  impl_->context = proj_context_create();
  const std::string target = "EPSG:" + std::to_string(zone.Epsg());
  PJ* raw = proj_create_crs_to_crs(impl_->context, "EPSG:4326", target.c_str(), nullptr);
  if (raw != nullptr) {
    impl_->transform = proj_normalize_for_visualization(impl_->context, raw);
    proj_destroy(raw);
  }
  if (impl_->transform == nullptr) {
    const int error = proj_context_errno(impl_->context);
    throw IoError("camera: PROJ cannot create the transformation EPSG:4326 -> " + target + ": " +
                  proj_context_errno_string(impl_->context, error) +
                  "; check the PROJ installation (proj.db)");
  }
}

UtmProjection::~UtmProjection() = default;
UtmProjection::UtmProjection(UtmProjection&&) noexcept = default;
UtmProjection& UtmProjection::operator=(UtmProjection&&) noexcept = default;

Eigen::Vector2d UtmProjection::UtmFromLonLat(const Eigen::Vector2d& lon_lat_deg) const {
  Eigen::Matrix2Xd points = lon_lat_deg;
  UtmFromLonLatInPlace(&points);
  return points.col(0);
}

Eigen::Vector2d UtmProjection::LonLatFromUtm(const Eigen::Vector2d& easting_northing_m) const {
  Eigen::Matrix2Xd points = easting_northing_m;
  LonLatFromUtmInPlace(&points);
  return points.col(0);
}

void UtmProjection::UtmFromLonLatInPlace(Eigen::Matrix2Xd* points) const {
  impl_->Transform(PJ_FWD, points);
}

void UtmProjection::LonLatFromUtmInPlace(Eigen::Matrix2Xd* points) const {
  impl_->Transform(PJ_INV, points);
}

}  // namespace eogs::camera
