#include "dsm/render_products.h"

#include "dsm/run_manifest.h"
#include "util/atomic_file.h"
#include "util/error.h"

#include <Eigen/LU>
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace eogs::dsm {
namespace {

// Ground geometry of a nadir camera's pixel grid: pixel corner (col, row) (GDAL convention) ->
// (E, N) = origin + col·d_col + row·d_row, metres.
struct PixelToUtm {
  Eigen::Vector2d origin, d_col, d_row;
};

PixelToUtm NadirPixelToUtm(const camera::AffineCamera& nadir, const io::SceneFrameRecord& frame) {
  const Eigen::Matrix3d a_inverse = nadir.A.inverse();
  if (std::abs(a_inverse(0, 2)) > 1e-12 || std::abs(a_inverse(1, 2)) > 1e-12) {
    throw InputError(
        "render: the nadir camera's ground position depends on the altitude; "
        "expected a vertical camera (nadir.A)");
  }
  // Normalised u = 2·col/W − 1 at a GDAL corner coordinate col (camera/pixel_convention.h).
  const auto utm = [&](double col, double row) {
    const Eigen::Vector3d uva(2.0 * col / nadir.width - 1.0, 2.0 * row / nadir.height - 1.0, 0.0);
    const Eigen::Vector3d x = a_inverse * (uva - nadir.b);
    return Eigen::Vector2d(x.x() * frame.scale_m + frame.center_utm.x(),
                           x.y() * frame.scale_m + frame.center_utm.y());
  };
  PixelToUtm m;
  m.origin = utm(0, 0);
  m.d_col = utm(1, 0) - m.origin;
  m.d_row = utm(0, 1) - m.origin;
  return m;
}

// Re-samples (exactly, by index) an image of the nadir grid into a north-up grid and returns
// its geotransform.
util::ImageF NorthUp(const util::ImageF& image,
                     const PixelToUtm& m,
                     std::array<double, 6>* geotransform) {
  const double tol = 1e-9 * (m.d_col.norm() + m.d_row.norm());
  const bool swapped = std::abs(m.d_col.x()) <= tol && std::abs(m.d_row.y()) <= tol;
  const bool straight = std::abs(m.d_col.y()) <= tol && std::abs(m.d_row.x()) <= tol;
  if (!swapped && !straight) {
    throw InputError(
        "render: the nadir camera is rotated against UTM; expected axis-aligned "
        "pixels (nadir.A)");
  }
  const int w = image.width(), h = image.height();
  // Source axis along east (0 = columns) and its step; same for north.
  const int east_axis = swapped ? 1 : 0;
  const double de = swapped ? m.d_row.x() : m.d_col.x();
  const double dn = swapped ? m.d_col.y() : m.d_row.y();
  const int n_east = east_axis == 0 ? w : h;
  const int n_north = east_axis == 0 ? h : w;
  util::ImageF out(image.channels(), n_north, n_east);
  for (int c = 0; c < image.channels(); ++c) {
    for (int oy = 0; oy < n_north; ++oy) {
      const int north_index = dn > 0 ? n_north - 1 - oy : oy;  // row 0 = northernmost
      for (int ox = 0; ox < n_east; ++ox) {
        const int east_index = de > 0 ? ox : n_east - 1 - ox;
        const int col = east_axis == 0 ? east_index : north_index;
        const int row = east_axis == 0 ? north_index : east_index;
        out.at(c, oy, ox) = image.at(c, row, col);
      }
    }
  }
  const Eigen::Vector2d far = m.origin + m.d_col * w + m.d_row * h;
  *geotransform = {std::min(m.origin.x(), far.x()),
                   std::abs(de),
                   0.0,
                   std::max(m.origin.y(), far.y()),
                   0.0,
                   -std::abs(dn)};
  return out;
}

}  // namespace

RenderedRunView RenderRunView(const train::TrainedRun& run, const std::string& view_name) {
  const io::SceneManifest& manifest = RunManifest(run, "render");
  if (manifest.views.empty()) {
    throw InputError("render: the scene manifest has no view (views) [" + run.scene_manifest_path +
                     "]");
  }
  RenderedRunView out;
  out.view_name = view_name;
  if (view_name == kNadirViewName) {
    out.split = "virtual";
    out.appearance = "test average";
    // The nadir's sun is the first view's (METHOD §1.6), rescaled so that it climbs 1 m per
    // unit of the nadir's altitude row.
    Eigen::Vector3d sun = manifest.views.front().sun_direction_world;
    const double climb = manifest.nadir.A.row(2).dot(sun);
    std::optional<Eigen::Vector3d> sun_direction;
    if (std::abs(climb) > 0) sun_direction = sun / climb;
    out.render =
        train::RenderWithAppearance(run, manifest.nadir, sun_direction, run.test_appearance);
    out.georeferenced = true;
    out.epsg = manifest.frame.epsg;
    std::array<double, 6> gt{};
    const PixelToUtm m = NadirPixelToUtm(manifest.nadir, manifest.frame);
    out.render.raw = NorthUp(out.render.raw, m, &gt);
    out.render.shaded = NorthUp(out.render.shaded, m, &gt);
    out.render.shadow = NorthUp(out.render.shadow, m, &gt);
    out.render.altitude_m = NorthUp(out.render.altitude_m, m, &gt);
    out.render.opacity = NorthUp(out.render.opacity, m, &gt);
    out.geotransform = gt;
    return out;
  }
  const io::ManifestView* view = nullptr;
  std::string names;
  for (const io::ManifestView& v : manifest.views) {
    if (v.name == view_name) view = &v;
    names += (names.empty() ? "" : ", ") + v.name;
  }
  if (view == nullptr) {
    throw InputError("render: no view '" + view_name +
                     "' in the scene manifest; expected nadir or "
                     "one of " +
                     names + " (--view=" + view_name + ") [" + run.scene_manifest_path + "]");
  }
  out.split = view->split;
  const bool trained =
      std::find(run.view_names.begin(), run.view_names.end(), view_name) != run.view_names.end();
  out.appearance = trained ? "training view" : "test average";
  out.render = train::RenderWithAppearance(
      run, view->camera, view->sun_direction_world, run.AppearanceFor(view_name));
  return out;
}

io::GeoRaster ProductRaster(const RenderedRunView& view, const std::string& what) {
  io::GeoRaster r;
  if (what == "image") {
    r.data = view.render.shaded;
    const bool rgb = r.data.channels() == 3;
    r.band_descriptions =
        rgb ? std::vector<std::string>{"red", "green", "blue"} : std::vector<std::string>{"pan"};
    r.band_units.assign(r.data.channels(), "");
  } else if (what == "altitude") {
    r.data = view.render.altitude_m;
    r.band_descriptions = {"altitude (WGS 84 ellipsoidal height)"};
    r.band_units = {"metre"};
  } else if (what == "shadow") {
    r.data = view.render.shadow;
    r.band_descriptions = {"shadow factor (1 = lit)"};
    r.band_units = {""};
  } else if (what == "opacity") {
    r.data = view.render.opacity;
    r.band_descriptions = {"accumulated opacity"};
    r.band_units = {""};
  } else {
    throw ConfigError("render: unknown product '" + what +
                      "'; expected image, altitude, shadow or opacity (--what=" + what + ")");
  }
  r.metadata["EOGS_VIEW"] = view.view_name;
  r.metadata["EOGS_VIEW_SPLIT"] = view.split;
  r.metadata["EOGS_APPEARANCE"] = view.appearance;
  if (view.georeferenced) {
    r.has_geotransform = true;
    r.geotransform = view.geotransform;
    r.epsg = view.epsg;
    r.crs_wkt = io::CrsWktFromUserInput("EPSG:" + std::to_string(view.epsg), "frame.epsg");
  }
  return r;
}

void WritePng8Bit(const std::string& path, const io::GeoRaster& raster) {
  const int bands = raster.bands(), w = raster.width(), h = raster.height();
  if (bands != 1 && bands != 3) {
    throw InternalError("render: PNG takes 1 or 3 bands, got " + std::to_string(bands));
  }
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDriver* png = GetGDALDriverManager()->GetDriverByName("PNG");
  if (mem == nullptr || png == nullptr) throw IoError("render: GDAL has no MEM or PNG driver");
  std::unique_ptr<GDALDataset, void (*)(GDALDataset*)> ds(
      mem->Create("", w, h, bands, GDT_Byte, nullptr), [](GDALDataset* d) { GDALClose(d); });
  if (!ds) throw IoError("render: cannot write '" + path + "': in-memory raster failed");
  std::vector<std::uint8_t> plane(static_cast<std::size_t>(w) * h);
  for (int b = 0; b < bands; ++b) {
    const float* src = raster.data.plane(b);
    for (std::size_t k = 0; k < plane.size(); ++k) {
      const float v = std::isfinite(src[k]) ? std::clamp(src[k], 0.0f, 1.0f) : 0.0f;
      plane[k] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
    }
    if (ds->GetRasterBand(b + 1)->RasterIO(
            GF_Write, 0, 0, w, h, plane.data(), w, h, GDT_Byte, 0, 0, nullptr) != CE_None)
      throw IoError("render: cannot write '" + path + "': in-memory raster failed");
  }
  const std::string tmp = util::TemporaryPathFor(path);
  GDALDataset* copy = png->CreateCopy(tmp.c_str(), ds.get(), FALSE, nullptr, nullptr, nullptr);
  if (copy == nullptr) {
    std::filesystem::remove(tmp);
    throw IoError("render: cannot write '" + path + "': " + CPLGetLastErrorMsg());
  }
  GDALClose(copy);
  std::filesystem::remove(tmp + ".aux.xml");
  util::CommitTemporary(tmp, path);
}

}  // namespace eogs::dsm
