// Geodetic (WGS 84 longitude/latitude, degrees) <-> UTM (easting, northing, metres) on the WGS 84
// datum. Heights are ellipsoidal (WGS 84, metres) everywhere in eogs and pass through untouched:
// UTM here is a 2D map projection, there is no vertical datum change. The zone comes from
// GeographicLib; the transformation goes through PROJ (EPSG:4326 -> EPSG:326xx / 327xx, with
// PROJ's normalised axis order lon, lat -> easting, northing).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>

namespace eogs::camera {

struct UtmZone {
  int zone = 0;       // 1..60
  bool north = true;  // hemisphere
  // EPSG code of WGS 84 / UTM: 32600 + zone (north) or 32700 + zone (south).
  int Epsg() const { return (north ? 32600 : 32700) + zone; }
  // e.g. "17N".
  std::string Name() const { return std::to_string(zone) + (north ? "N" : "S"); }
  bool operator==(const UtmZone&) const = default;
};

// Standard UTM zone of a point (GeographicLib::UTMUPS::StandardZone, which includes the Norway
// and Svalbard exceptions). Throws InputError for non-finite input or a point in the polar UPS
// regions (latitude < -80 or >= 84), where UTM is not defined.
UtmZone UtmZoneOf(double lon_deg, double lat_deg);

// A PROJ transformation WGS 84 geographic <-> WGS 84 / UTM zone. Creating one costs a PROJ
// database lookup (milliseconds); keep it for many points. Safe to use from several threads (calls
// on one object are serialised internally); use one object per thread for parallel throughput.
class UtmProjection {
 public:
  // Throws IoError when PROJ cannot build the transformation (broken PROJ installation).
  explicit UtmProjection(UtmZone zone);
  ~UtmProjection();
  UtmProjection(UtmProjection&&) noexcept;
  UtmProjection& operator=(UtmProjection&&) noexcept;
  UtmProjection(const UtmProjection&) = delete;
  UtmProjection& operator=(const UtmProjection&) = delete;

  const UtmZone& zone() const { return zone_; }

  // (lon_deg, lat_deg) -> (easting_m, northing_m).
  Eigen::Vector2d UtmFromLonLat(const Eigen::Vector2d& lon_lat_deg) const;
  // (easting_m, northing_m) -> (lon_deg, lat_deg).
  Eigen::Vector2d LonLatFromUtm(const Eigen::Vector2d& easting_northing_m) const;

  // Batched versions, in place: columns are points, [2, N] lon/lat <-> easting/northing. One PROJ
  // call for all points. Throws NumericError when PROJ fails on a point (e.g. far outside the
  // zone).
  void UtmFromLonLatInPlace(Eigen::Matrix2Xd* points) const;
  void LonLatFromUtmInPlace(Eigen::Matrix2Xd* points) const;

 private:
  struct Impl;
  UtmZone zone_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eogs::camera
