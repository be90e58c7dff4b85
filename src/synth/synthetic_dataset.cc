#include "synth/synthetic_dataset.h"

#include "camera/local_frame.h"
#include "io/image_writer.h"
#include "io/raster_io.h"
#include "synth/random.h"
#include "util/atomic_file.h"
#include "util/error.h"

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <system_error>

namespace eogs::synth {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

std::string FormatValue(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

void Require(bool ok, const std::string& field, double value, const std::string& expected) {
  if (!ok) {
    throw ConfigError("synth: invalid option; expected " + expected + " (" + field + "=" +
                      FormatValue(value) + ")");
  }
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
long DaysFromCivil(int y, int m, int d) {
  y -= m <= 2;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const long yoe = y - era * 400;
  const long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

void CivilFromDays(long z, int* y, int* m, int* d) {
  z += 719468;
  const long era = (z >= 0 ? z : z - 146096) / 146097;
  const long doe = z - era * 146097;
  const long yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const long doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const long mp = (5 * doy + 2) / 153;
  *d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  *m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  *y = static_cast<int>(yoe + era * 400 + (*m <= 2));
}

std::string IsoTime(long seconds_since_epoch) {
  const long days = seconds_since_epoch / 86400, s = seconds_since_epoch % 86400;
  int y, m, d;
  CivilFromDays(days, &y, &m, &d);
  char text[64];
  std::snprintf(text,
                sizeof text,
                "%04d-%02d-%02dT%02ld:%02ld:%02ldZ",
                y,
                m,
                d,
                s / 3600,
                s / 60 % 60,
                s % 60);
  return text;
}

// Sun position (azimuth cw from north, elevation) from the Astronomical Almanac's low-precision
// formulas (about 0.01 deg over 1950-2050), without refraction.
void SunPosition(long seconds_since_epoch,
                 double lon_deg,
                 double lat_deg,
                 double* azimuth_deg,
                 double* elevation_deg) {
  const double n = seconds_since_epoch / 86400.0 + 2440587.5 - 2451545.0;  // days from J2000.0
  const double l = std::fmod(280.460 + 0.9856474 * n, 360.0);
  const double g = std::fmod(357.528 + 0.9856003 * n, 360.0) * kDegToRad;
  const double lambda = (l + 1.915 * std::sin(g) + 0.020 * std::sin(2 * g)) * kDegToRad;
  const double epsilon = (23.439 - 4e-7 * n) * kDegToRad;
  const double ra = std::atan2(std::cos(epsilon) * std::sin(lambda), std::cos(lambda));
  const double dec = std::asin(std::sin(epsilon) * std::sin(lambda));
  const double gmst_h = std::fmod(18.697374558 + 24.06570982441908 * n, 24.0);
  const double ha = (gmst_h * 15.0 + lon_deg) * kDegToRad - ra;
  const double phi = lat_deg * kDegToRad;
  const double el =
      std::asin(std::sin(phi) * std::sin(dec) + std::cos(phi) * std::cos(dec) * std::cos(ha));
  double az =
      std::atan2(-std::sin(ha), std::tan(dec) * std::cos(phi) - std::sin(phi) * std::cos(ha));
  az = std::fmod(az / kDegToRad + 360.0, 360.0);
  *azimuth_deg = az;
  *elevation_deg = el / kDegToRad;
}

std::string ViewName(int index) {
  char text[32];
  std::snprintf(text, sizeof text, "SYN_%03d_PAN", index + 1);
  return text;
}

// The exact chain scene cell (col, row, h) -> UTM -> geodetic -> ENU, and its first-order
// inverse ENU -> cell (CellFromEnu) from central differences at the scene centre.
struct Georeference {
  const Scene& scene;
  const camera::UtmProjection& utm;
  const LocalTangentFrame& tangent;
  Eigen::Vector3d GeodeticOfCell(const Eigen::Vector3d& cell) const {
    const Eigen::Vector2d ll =
        utm.LonLatFromUtm({scene.EastingOfCol(cell.x()), scene.NorthingOfRow(cell.y())});
    return {ll.x(), ll.y(), cell.z()};
  }
  Eigen::Vector3d EnuOfCell(const Eigen::Vector3d& cell) const {
    return tangent.EnuFromGeodetic(GeodeticOfCell(cell));
  }
  CellFromEnu Linearize(const Eigen::Vector3d& cell_center) const {
    const double step[3] = {100.0, 100.0, 10.0};
    Eigen::Matrix3d enu_from_cell;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(k) = step[k];
      enu_from_cell.col(k) =
          (EnuOfCell(cell_center + d) - EnuOfCell(cell_center - d)) / (2 * step[k]);
    }
    CellFromEnu result;
    result.linear = enu_from_cell.inverse();
    result.offset = cell_center - result.linear * EnuOfCell(cell_center);
    return result;
  }
};

}  // namespace

void SynthOptions::Check() const {
  scene.Check();
  Require(num_views >= 1 && num_views <= 99, "views", num_views, "1..99 views");
  Require(gsd_m > 0 && gsd_m <= 5, "gsd_m", gsd_m, "a GSD in (0, 5] m");
  Require(pointing_error_px >= 0 && pointing_error_px <= 50,
          "pointing_error_px",
          pointing_error_px,
          "a pointing error in [0, 50] px");
  Require(min_off_nadir_deg >= 0 && min_off_nadir_deg <= 45,
          "min_off_nadir_deg",
          min_off_nadir_deg,
          "an angle in [0, 45] deg");
  Require(max_off_nadir_deg >= min_off_nadir_deg && max_off_nadir_deg <= 45,
          "max_off_nadir_deg",
          max_off_nadir_deg,
          "an angle in [min_off_nadir_deg, 45] deg");
  Require(supersampling >= 1 && supersampling <= 8,
          "supersampling",
          supersampling,
          "1..8 rays per axis");
  Require(truth_gsd_m > 0 && truth_gsd_m <= 10, "truth_gsd_m", truth_gsd_m, "a cell in (0, 10] m");
  const double cells = scene.size_m / truth_gsd_m;
  Require(std::abs(cells - std::round(cells)) < 1e-6,
          "truth_gsd_m",
          truth_gsd_m,
          "a cell that divides size_m");
  Require(image_margin_m >= 0 && image_margin_m <= std::min(100.0, scene.domain_margin_m),
          "image_margin_m",
          image_margin_m,
          "a margin in [0, min(100, domain_margin_m)] m");
}

SyntheticDataset GenerateSyntheticDataset(const SynthOptions& options_in,
                                          const util::ProgressFn& progress) {
  const auto start = std::chrono::steady_clock::now();
  SynthOptions options = options_in;
  options.scene.seed = options.seed;
  options.Check();
  const util::ProgressFn report = progress ? progress : util::NoProgress();

  SyntheticDataset ds;
  ds.options = options;
  ds.scene = GenerateScene(options.scene);
  const Scene& scene = ds.scene;
  if (!report(0.1, "scene")) throw Error("synth: cancelled");

  const camera::UtmZone zone{options.scene.utm_zone, options.scene.utm_north};
  const camera::UtmProjection utm(zone);
  ds.center_easting_m = options.scene.origin_easting_m + 0.5 * options.scene.size_m;
  ds.center_northing_m = options.scene.origin_northing_m + 0.5 * options.scene.size_m;
  ds.center_height_m = options.scene.ground_height_m;
  const Eigen::Vector2d center_ll = utm.LonLatFromUtm({ds.center_easting_m, ds.center_northing_m});
  ds.center_lon_deg = center_ll.x();
  ds.center_lat_deg = center_ll.y();
  const LocalTangentFrame tangent({center_ll.x(), center_ll.y(), ds.center_height_m});
  const Georeference geo{scene, utm, tangent};
  const Eigen::Vector3d center_cell(scene.ColOfEasting(ds.center_easting_m),
                                    scene.RowOfNorthing(ds.center_northing_m),
                                    ds.center_height_m);
  ds.cell_from_enu = geo.Linearize(center_cell);

  // Ground corners the images must cover (square + margin, lowest and highest surface).
  Eigen::Matrix3Xd cover(3, 8);
  const double m = options.image_margin_m, s = options.scene.size_m;
  for (int k = 0; k < 8; ++k) {
    const double e = options.scene.origin_easting_m + ((k & 1) ? s + m : -m);
    const double n = options.scene.origin_northing_m + ((k & 2) ? s + m : -m);
    const double h = (k & 4) ? scene.max_height_m : scene.min_height_m;
    cover.col(k) = geo.EnuOfCell({scene.ColOfEasting(e), scene.RowOfNorthing(n), h});
  }
  const double h_lo = std::floor(scene.min_height_m) - 5.0,
               h_hi = std::ceil(scene.max_height_m) + 5.0;

  Rng rng(HashCombine(options.seed, 0x7135));
  const int n_views = options.num_views;
  // Test views: every sixth (as DFC2019's 2 of 10), never the first.
  const long base_day = DaysFromCivil(2014, 10, 5);
  bool reference_done = false;
  for (int k = 0; k < n_views; ++k) {
    SyntheticView v;
    v.name = ViewName(k);
    v.test = n_views >= 2 && k % 6 == 5;
    // Geometry spread: off-nadir stratified over [min, max], azimuths by the golden angle.
    const double u = std::fmod(0.5 + k * 0.6180339887 + 0.1 * rng.Uniform(), 1.0);
    v.geometry.off_nadir_deg =
        options.min_off_nadir_deg + u * (options.max_off_nadir_deg - options.min_off_nadir_deg);
    v.geometry.satellite_azimuth_deg =
        std::fmod(37.0 + k * 137.50776 + rng.Uniform(-10, 10) + 360.0, 360.0);
    v.geometry.gsd_m = options.gsd_m;
    v.camera = MakePushbroomCamera(v.geometry);
    FrameCamera(cover, 0.0, &v.camera);
    // Date: about two months apart from 2014-10-05, around 16:00 UTC (11:00 local, WV-3's pass).
    const long day = base_day + k * 61 + rng.Int(-20, 20);
    const long seconds = day * 86400 + 15 * 3600 + 50 * 60 + rng.Int(0, 1200);
    v.acquisition_time = IsoTime(seconds);
    SunPosition(seconds,
                ds.center_lon_deg,
                ds.center_lat_deg,
                &v.sun.sun_azimuth_deg,
                &v.sun.sun_elevation_deg);
    v.sun.sky_irradiance = 0.18 + 0.08 * rng.Uniform();
    v.sensor.gain_dn = 1700.0 * (1.0 + 0.1 * rng.Normal()) *
                       std::max(0.3, std::sin(v.sun.sun_elevation_deg * kDegToRad)) / 0.75;
    v.sensor.offset_dn = 40.0 + 15.0 * rng.Normal();
    const double pe_c = rng.Uniform(-1, 1), pe_r = rng.Uniform(-1, 1);
    if (!v.test && !reference_done) {
      reference_done = true;  // the reference view: RPC exact
    } else {
      v.pointing_col_px = options.pointing_error_px * pe_c;
      v.pointing_row_px = options.pointing_error_px * pe_r;
    }
    // RPC fit box: the image corners localised at the lowest and highest heights.
    GeodeticBox box{1e9, -1e9, 1e9, -1e9, h_lo, h_hi};
    for (int c = 0; c < 8; ++c) {
      Eigen::Vector3d o, d;
      v.camera.Ray(
          (c & 1) ? v.camera.width - 0.5 : -0.5, (c & 2) ? v.camera.height - 0.5 : -0.5, &o, &d);
      const Eigen::Vector3d oc = ds.cell_from_enu.linear * o + ds.cell_from_enu.offset;
      const Eigen::Vector3d dc = ds.cell_from_enu.linear * d;
      const double h = (c & 4) ? h_hi : h_lo;
      const Eigen::Vector3d cell = oc + (h - oc.z()) / dc.z() * dc;
      const Eigen::Vector3d llh = geo.GeodeticOfCell(cell);
      box.min_lon_deg = std::min(box.min_lon_deg, llh.x());
      box.max_lon_deg = std::max(box.max_lon_deg, llh.x());
      box.min_lat_deg = std::min(box.min_lat_deg, llh.y());
      box.max_lat_deg = std::max(box.max_lat_deg, llh.y());
    }
    v.rpc_box = box;
    const PushbroomCamera& cam = v.camera;
    v.rpc = FitRpc(
        [&](const Eigen::Vector3d& llh) { return cam.Project(tangent.EnuFromGeodetic(llh)); },
        box,
        cam.width,
        cam.height,
        RpcFitOptions{},
        &v.rpc_fit);
    // Render.
    const auto t0 = std::chrono::steady_clock::now();
    const util::ImageF albedo = DateAlbedo(scene, HashCombine(options.seed, 1000 + k));
    RenderOptions ro;
    ro.supersampling = options.supersampling;
    ro.pointing_col_px = v.pointing_col_px;
    ro.pointing_row_px = v.pointing_row_px;
    ro.rgb = options.rgb;
    ro.noise_seed = HashCombine(options.seed, 2000 + k);
    const double f0 = 0.1 + 0.9 * k / n_views, f1 = 0.1 + 0.9 * (k + 1) / n_views;
    v.image = RenderView(scene,
                         albedo,
                         cam,
                         ds.cell_from_enu,
                         v.sun,
                         v.sensor,
                         ro,
                         util::SubProgress(report, f0, f1));
    v.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ds.views.push_back(std::move(v));
  }
  ds.generate_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return ds;
}

namespace {

json RpcJson(const camera::RpcCoefficients& r) {
  auto arr = [](const std::array<double, 20>& a) {
    return json(std::vector<double>(a.begin(), a.end()));
  };
  return {{"row_offset", r.line_off},
          {"col_offset", r.samp_off},
          {"lat_offset", r.lat_off},
          {"lon_offset", r.long_off},
          {"alt_offset", r.height_off},
          {"row_scale", r.line_scale},
          {"col_scale", r.samp_scale},
          {"lat_scale", r.lat_scale},
          {"lon_scale", r.long_scale},
          {"alt_scale", r.height_scale},
          {"row_num", arr(r.line_num)},
          {"row_den", arr(r.line_den)},
          {"col_num", arr(r.samp_num)},
          {"col_den", arr(r.samp_den)}};
}

std::string Compact(const std::string& iso) {
  std::string out;
  for (char c : iso.substr(0, 19))
    if (std::isdigit(static_cast<unsigned char>(c))) out += c;
  return out;
}

std::string Fixed(double v, const char* format) {
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

}  // namespace

void WriteSyntheticDataset(const SyntheticDataset& ds, const std::string& dir) {
  const SynthOptions& o = ds.options;
  const Scene& scene = ds.scene;
  std::error_code ec;
  for (const char* sub : {"images", "rpc_raw", "truth"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec)
      throw IoError("io: cannot create '" + (fs::path(dir) / sub).string() + "': " + ec.message());
  }
  const fs::path images = fs::path(dir) / "images", rpc_dir = fs::path(dir) / "rpc_raw",
                 truth = fs::path(dir) / "truth";
  const camera::UtmProjection utm({o.scene.utm_zone, o.scene.utm_north});

  std::string train_list, test_list;
  json views = json::array();
  for (const SyntheticView& v : ds.views) {
    io::SatelliteImageWriteOptions wo;
    wo.significant_bits = 11;
    wo.acquisition_time_utc = v.acquisition_time;
    wo.image_id = "eogs synth " + v.name;
    io::Use00aValues use;
    use.sun_azimuth_deg = v.sun.sun_azimuth_deg;
    use.sun_elevation_deg = v.sun.sun_elevation_deg;
    use.obliquity_deg = v.camera.incidence_deg;
    use.mean_gsd_m = v.geometry.gsd_m / std::cos(v.camera.incidence_deg * kDegToRad);
    use.dynamic_range = 2047;
    wo.use00a = use;
    io::ImdSidecar imd;
    imd.first_line_time_utc = v.acquisition_time;
    imd.generation_time_utc = v.acquisition_time;
    imd.num_rows = v.camera.height;
    imd.num_columns = v.camera.width;
    imd.mean_sun_azimuth_deg = v.sun.sun_azimuth_deg;
    imd.mean_sun_elevation_deg = v.sun.sun_elevation_deg;
    imd.mean_satellite_azimuth_deg = v.geometry.satellite_azimuth_deg;
    imd.mean_satellite_elevation_deg = v.camera.satellite_elevation_deg;
    imd.mean_off_nadir_deg = v.geometry.off_nadir_deg;
    imd.mean_gsd_m = use.mean_gsd_m;
    imd.avg_line_rate_hz = 1.0 / v.camera.line_period_s;
    const std::string base = (images / v.name).string();
    io::WriteNitfWithRpc(base + ".ntf", v.image.pan, v.rpc, wo);
    io::WriteImd(base + ".IMD", imd);
    if (o.geotiff) io::WriteGeoTiffWithRpc(base + ".tif", v.image.pan, v.rpc, wo);
    if (o.rgb) {
      std::string rgb_name = v.name;
      rgb_name.replace(rgb_name.size() - 3, 3, "RGB");
      io::ImdSidecar rgb_imd = imd;
      rgb_imd.band_id = "RGB";
      io::WriteNitfWithRpc((images / rgb_name).string() + ".ntf", v.image.rgb, v.rpc, wo);
      io::WriteImd((images / rgb_name).string() + ".IMD", rgb_imd);
      if (o.geotiff)
        io::WriteGeoTiffWithRpc((images / rgb_name).string() + ".tif", v.image.rgb, v.rpc, wo);
    }
    // Research-layout JSON (METHOD §1.1): footprint = image corners at the scene's ground height.
    json footprint = json::array();
    const camera::RpcModel rpc_model(v.rpc);
    for (const auto& corner : {Eigen::Vector2d(-0.5, -0.5),
                               Eigen::Vector2d(v.camera.width - 0.5, -0.5),
                               Eigen::Vector2d(v.camera.width - 0.5, v.camera.height - 0.5),
                               Eigen::Vector2d(-0.5, v.camera.height - 0.5)}) {
      const Eigen::Vector2d ll = rpc_model.Localize(corner, ds.center_height_m);
      footprint.push_back({ll.x(), ll.y()});
    }
    json research = {{"img", v.name + ".ntf"},
                     {"height", v.camera.height},
                     {"width", v.camera.width},
                     {"sun_elevation", Fixed(v.sun.sun_elevation_deg, "%+.1f")},
                     {"sun_azimuth", Fixed(v.sun.sun_azimuth_deg, "%.1f")},
                     {"acquisition_date", Compact(v.acquisition_time)},
                     {"geojson", {{"coordinates", json::array({footprint})}, {"type", "Polygon"}}},
                     {"min_alt", std::floor(scene.min_height_m) - 1},
                     {"max_alt", std::ceil(scene.max_height_m) + 1},
                     {"rpc", RpcJson(v.rpc)}};
    util::WriteFileAtomically((rpc_dir / (v.name + ".json")).string(), research.dump(2) + "\n");
    std::string& list = v.test ? test_list : train_list;
    list += (list.empty() ? "" : "\n") + v.name + ".json";

    views.push_back(
        {{"name", v.name},
         {"split", v.test ? "test" : "train"},
         {"image", "images/" + v.name + ".ntf"},
         {"width", v.camera.width},
         {"height", v.camera.height},
         {"acquisition_time", v.acquisition_time},
         {"off_nadir_deg", v.geometry.off_nadir_deg},
         {"incidence_deg", v.camera.incidence_deg},
         {"satellite_azimuth_deg", v.geometry.satellite_azimuth_deg},
         {"satellite_elevation_deg", v.camera.satellite_elevation_deg},
         {"sun_azimuth_deg", v.sun.sun_azimuth_deg},
         {"sun_elevation_deg", v.sun.sun_elevation_deg},
         {"sky_irradiance", v.sun.sky_irradiance},
         {"gain_dn", v.sensor.gain_dn},
         {"offset_dn", v.sensor.offset_dn},
         {"read_noise_dn", v.sensor.read_noise_dn},
         {"shot_noise_dn_per_dn", v.sensor.shot_noise},
         {"pointing_error_px", {{"col", v.pointing_col_px}, {"row", v.pointing_row_px}}},
         {"shadow_fraction", v.image.shadow_fraction},
         {"rpc_fit",
          {{"fit_rms_px", v.rpc_fit.fit_rms_px},
           {"fit_max_px", v.rpc_fit.fit_max_px},
           {"check_rms_px", v.rpc_fit.check_rms_px},
           {"check_max_px", v.rpc_fit.check_max_px},
           {"fit_points", v.rpc_fit.fit_points},
           {"check_points", v.rpc_fit.check_points}}},
         {"pushbroom",
          {{"satellite_enu_m",
            {v.camera.satellite_enu_m.x(),
             v.camera.satellite_enu_m.y(),
             v.camera.satellite_enu_m.z()}},
           {"velocity_enu_m_s",
            {v.camera.velocity_enu_m_s.x(),
             v.camera.velocity_enu_m_s.y(),
             v.camera.velocity_enu_m_s.z()}},
           {"focal_px", v.camera.focal_px},
           {"line_period_s", v.camera.line_period_s},
           {"col_center", v.camera.col_center},
           {"row_center", v.camera.row_center}}}});
  }
  util::WriteFileAtomically((fs::path(dir) / "train.txt").string(), train_list);
  util::WriteFileAtomically((fs::path(dir) / "test.txt").string(), test_list);

  // Truth rasters on the DSM grid: the square, north-up, origin = its north-west corner.
  const int n = static_cast<int>(std::lround(o.scene.size_m / o.truth_gsd_m));
  io::GeoRaster dsm;
  dsm.data = util::ImageF(1, n, n);
  dsm.geotransform = {o.scene.origin_easting_m,
                      o.truth_gsd_m,
                      0.0,
                      o.scene.origin_northing_m + o.scene.size_m,
                      0.0,
                      -o.truth_gsd_m};
  dsm.has_geotransform = true;
  dsm.crs_wkt = io::CrsWktFromUserInput(
      "EPSG:" + std::to_string(camera::UtmZone{o.scene.utm_zone, o.scene.utm_north}.Epsg()),
      "utm_zone");
  io::GeoRaster cls = dsm;
  util::Image<std::uint8_t> tree_mask(1, n, n, 1);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const double e = o.scene.origin_easting_m + (c + 0.5) * o.truth_gsd_m;
      const double north = o.scene.origin_northing_m + o.scene.size_m - (r + 0.5) * o.truth_gsd_m;
      const double sc = scene.ColOfEasting(e), sr = scene.RowOfNorthing(north);
      dsm.data.at(0, r, c) = scene.HeightAt(sc, sr);
      const int ci = std::clamp(static_cast<int>(std::floor(sc + 0.5)), 0, scene.cols - 1);
      const int ri = std::clamp(static_cast<int>(std::floor(sr + 0.5)), 0, scene.rows - 1);
      const std::uint8_t k = scene.class_code.at(0, ri, ci);
      cls.data.at(0, r, c) = k;
      if (k == kClassHighVegetation) tree_mask.at(0, r, c) = 0;
    }
  }
  dsm.band_descriptions = {"height above the WGS 84 ellipsoid"};
  dsm.band_units = {"metre"};
  dsm.metadata = {{"EOGS_PRODUCT", "synthetic truth DSM"},
                  {"EOGS_SYNTH_SEED", std::to_string(o.seed)}};
  cls.band_descriptions = {"ASPRS class (2 ground, 5 high vegetation, 6 building)"};
  cls.band_units = {""};
  cls.metadata = {{"EOGS_PRODUCT", "synthetic truth classification"}};
  io::WriteGeoRaster((truth / "SYN_DSM.tif").string(), dsm);
  io::WriteGeoRaster((truth / "SYN_CLS.tif").string(), cls);
  io::WritePng8((truth / "SYN_tree_mask.png").string(), tree_mask);
  util::WriteFileAtomically((truth / "SYN_DSM.txt").string(),
                            Fixed(o.scene.origin_easting_m, "%.6f") + "\n" +
                                Fixed(o.scene.origin_northing_m, "%.6f") + "\n" + Fixed(n, "%.6f") +
                                "\n" + Fixed(o.truth_gsd_m, "%.6f") + "\n");

  const CornerMarker& mk = scene.marker;
  json corners = json::array();
  for (const auto& [e, nn] : {std::pair{mk.west_m, mk.north_m},
                              std::pair{mk.east_m, mk.north_m},
                              std::pair{mk.east_m, mk.south_m},
                              std::pair{mk.west_m, mk.south_m}}) {
    const Eigen::Vector2d ll = utm.LonLatFromUtm({e, nn});
    corners.push_back(
        {{"easting_m", e}, {"northing_m", nn}, {"lon_deg", ll.x()}, {"lat_deg", ll.y()}});
  }
  json truth_json = {
      {"schema_version", "1.0"},
      {"generator", "eogs synth"},
      {"seed", o.seed},
      {"options",
       {{"size_m", o.scene.size_m},
        {"cell_m", o.scene.cell_m},
        {"domain_margin_m", o.scene.domain_margin_m},
        {"gsd_m", o.gsd_m},
        {"views", o.num_views},
        {"pointing_error_px", o.pointing_error_px},
        {"min_off_nadir_deg", o.min_off_nadir_deg},
        {"max_off_nadir_deg", o.max_off_nadir_deg},
        {"rgb", o.rgb},
        {"geotiff", o.geotiff},
        {"supersampling", o.supersampling},
        {"truth_gsd_m", o.truth_gsd_m},
        {"image_margin_m", o.image_margin_m},
        {"ground_height_m", o.scene.ground_height_m},
        {"terrain_relief_m", o.scene.terrain_relief_m},
        {"max_building_height_m", o.scene.max_building_height_m},
        {"building_cover", o.scene.building_cover}}},
      {"crs",
       {{"epsg", camera::UtmZone{o.scene.utm_zone, o.scene.utm_north}.Epsg()},
        {"heights", "metres above the WGS 84 ellipsoid"}}},
      {"scene",
       {{"origin_easting_m", o.scene.origin_easting_m},
        {"origin_northing_m", o.scene.origin_northing_m},
        {"center_lon_deg", ds.center_lon_deg},
        {"center_lat_deg", ds.center_lat_deg},
        {"center_height_m", ds.center_height_m},
        {"min_height_m", scene.min_height_m},
        {"max_height_m", scene.max_height_m},
        {"buildings", scene.num_buildings},
        {"building_fraction", scene.building_fraction},
        {"trees", scene.num_trees}}},
      {"marker",
       {{"description", "bright square on a dark square border, flat ground"},
        {"height_m", mk.height_m},
        {"bright_albedo", mk.bright_albedo},
        {"dark_albedo", mk.dark_albedo},
        {"corners_nw_ne_se_sw", corners}}},
      {"sensor_model",
       "straight-line orbit at constant velocity, fixed attitude, pushbroom line perpendicular to "
       "the "
       "track, pinhole across track, row = time; no Earth rotation, light time, aberration or "
       "refraction; satellite placed at 617 km over a 6371 km sphere"},
      {"pointing_error_convention",
       "image_col = rpc_col + pointing_error_px.col, image_row = rpc_row + pointing_error_px.row "
       "(RPC pixel coordinates, integers = pixel centres); the RPC is exact for the physical "
       "model, "
       "the rendered image is shifted"},
      {"views", views}};
  util::WriteFileAtomically((truth / "SYN_truth.json").string(), truth_json.dump(2) + "\n");
}

}  // namespace eogs::synth
