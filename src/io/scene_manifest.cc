#include "io/scene_manifest.h"

#include "util/atomic_file.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace eogs::io {
namespace {

using nlohmann::json;

json ToJson(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json ToJson(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

json ToJson(const camera::AffineCamera& c) {
  return {{"A", ToJson(c.A)}, {"b", ToJson(c.b)}, {"width", c.width}, {"height", c.height}};
}

json ToJson(const camera::RpcCoefficients& r) {
  return {{"line_off", r.line_off},
          {"samp_off", r.samp_off},
          {"lat_off", r.lat_off},
          {"long_off", r.long_off},
          {"height_off", r.height_off},
          {"line_scale", r.line_scale},
          {"samp_scale", r.samp_scale},
          {"lat_scale", r.lat_scale},
          {"long_scale", r.long_scale},
          {"height_scale", r.height_scale},
          {"line_num_coeff", r.line_num},
          {"line_den_coeff", r.line_den},
          {"samp_num_coeff", r.samp_num},
          {"samp_den_coeff", r.samp_den}};
}

// Reads fields with errors that name the JSON path and the file.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& what) const {
    throw InputError("scene: '" + where + "' " + what + " [" + file_ + "]");
  }

  const json& At(const json& j, const std::string& key, const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) Fail(where + key, "is missing");
    return j.at(key);
  }

  double Number(const json& j, const std::string& key, const std::string& where) const {
    const json& v = At(j, key, where);
    if (!v.is_number()) Fail(where + key, "must be a number");
    return v.get<double>();
  }

  int Int(const json& j, const std::string& key, const std::string& where) const {
    const json& v = At(j, key, where);
    if (!v.is_number_integer()) Fail(where + key, "must be an integer");
    return v.get<int>();
  }

  std::string String(const json& j, const std::string& key, const std::string& where) const {
    const json& v = At(j, key, where);
    if (!v.is_string()) Fail(where + key, "must be a string");
    return v.get<std::string>();
  }

  Eigen::Vector3d Vector3(const json& j, const std::string& key, const std::string& where) const {
    const json& v = At(j, key, where);
    if (!v.is_array() || v.size() != 3) Fail(where + key, "must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) Fail(where + key, "must be an array of 3 numbers");
      out[i] = v[i].get<double>();
    }
    return out;
  }

  Eigen::Matrix3d Matrix3(const json& j, const std::string& key, const std::string& where) const {
    const json& v = At(j, key, where);
    if (!v.is_array() || v.size() != 3) Fail(where + key, "must be a 3x3 array of numbers");
    Eigen::Matrix3d out;
    for (int r = 0; r < 3; ++r) {
      if (!v[r].is_array() || v[r].size() != 3) Fail(where + key, "must be a 3x3 array");
      for (int c = 0; c < 3; ++c) {
        if (!v[r][c].is_number()) Fail(where + key, "must be a 3x3 array of numbers");
        out(r, c) = v[r][c].get<double>();
      }
    }
    return out;
  }

  std::array<double, 20> Coefficients(const json& j,
                                      const std::string& key,
                                      const std::string& where) const {
    const json& v = At(j, key, where);
    if (!v.is_array() || v.size() != 20) Fail(where + key, "must be an array of 20 numbers");
    std::array<double, 20> out{};
    for (int i = 0; i < 20; ++i) {
      if (!v[i].is_number()) Fail(where + key, "must be an array of 20 numbers");
      out[i] = v[i].get<double>();
    }
    return out;
  }

  camera::AffineCamera Camera(const json& j,
                              const std::string& key,
                              const std::string& where) const {
    const json& c = At(j, key, where);
    const std::string w = where + key + ".";
    camera::AffineCamera cam;
    cam.A = Matrix3(c, "A", w);
    cam.b = Vector3(c, "b", w);
    cam.width = Int(c, "width", w);
    cam.height = Int(c, "height", w);
    if (cam.width <= 0 || cam.height <= 0) Fail(w + "width", "must be > 0");
    return cam;
  }

  camera::RpcCoefficients Rpc(const json& j, const std::string& where) const {
    const json& r = At(j, "rpc", where);
    const std::string w = where + "rpc.";
    camera::RpcCoefficients c;
    c.line_off = Number(r, "line_off", w);
    c.samp_off = Number(r, "samp_off", w);
    c.lat_off = Number(r, "lat_off", w);
    c.long_off = Number(r, "long_off", w);
    c.height_off = Number(r, "height_off", w);
    c.line_scale = Number(r, "line_scale", w);
    c.samp_scale = Number(r, "samp_scale", w);
    c.lat_scale = Number(r, "lat_scale", w);
    c.long_scale = Number(r, "long_scale", w);
    c.height_scale = Number(r, "height_scale", w);
    c.line_num = Coefficients(r, "line_num_coeff", w);
    c.line_den = Coefficients(r, "line_den_coeff", w);
    c.samp_num = Coefficients(r, "samp_num_coeff", w);
    c.samp_den = Coefficients(r, "samp_den_coeff", w);
    return c;
  }

 private:
  std::string file_;
};

}  // namespace

void WriteSceneManifest(const SceneManifest& m, const std::string& path) {
  json views = json::array();
  for (const ManifestView& v : m.views) {
    json jv = {
        {"name", v.name},
        {"image", v.image_path},
        {"width", v.width},
        {"height", v.height},
        {"bands", v.bands},
        {"bit_depth", v.bit_depth},
        {"rpc_source", v.rpc_source},
        {"rpc_path", v.rpc_path},
        {"rpc", ToJson(v.rpc)},
        {"sun",
         {{"azimuth_deg", v.sun.azimuth_deg},
          {"elevation_deg", v.sun.elevation_deg},
          {"source", v.sun.source}}},
        {"acquisition_time", v.acquisition_time},
        {"split", v.split},
        {"camera", ToJson(v.camera)},
        {"fit_residual_px", {{"rms", v.fit_residual.rms_px}, {"max", v.fit_residual.max_px}}},
        {"sun_camera", ToJson(v.sun_camera)},
        {"sun_direction_world", ToJson(v.sun_direction_world)}};
    if (v.pointing_correction) {
      const PointingCorrection& p = *v.pointing_correction;
      jv["pointing_correction_px"] = {{"col", p.col_px},
                                      {"row", p.row_px},
                                      {"residual_px", p.residual_px},
                                      {"num_tie_points", p.num_tie_points}};
    }
    views.push_back(std::move(jv));
  }
  const json doc = {{"schema_version", m.schema_version},
                    {"eogs_version", m.eogs_version},
                    {"crs",
                     {{"epsg", m.frame.epsg},
                      {"utm_zone", m.frame.utm_zone},
                      {"hemisphere", m.frame.north ? "N" : "S"},
                      {"vertical", "ellipsoidal height above WGS 84, metres"}}},
                    {"frame",
                     {{"center_utm", ToJson(m.frame.center_utm)},
                      {"scale_m", m.frame.scale_m},
                      {"min_world", ToJson(m.frame.min_world)},
                      {"max_world", ToJson(m.frame.max_world)}}},
                    {"height_range",
                     {{"min_m", m.height_range.min_m},
                      {"max_m", m.height_range.max_m},
                      {"method", m.height_range.method},
                      {"num_points", m.height_range.num_points},
                      {"low_percentile", m.height_range.low_percentile},
                      {"high_percentile", m.height_range.high_percentile},
                      {"margin_m", m.height_range.margin_m},
                      {"top_margin_m", m.height_range.top_margin_m}}},
                    {"affine_fit_grid", m.affine_fit_grid},
                    {"views", views},
                    {"nadir", ToJson(m.nadir)}};
  util::WriteFileAtomically(path, doc.dump(2) + "\n");
}

SceneManifest ReadSceneManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("scene: cannot open '" + path + "'");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError("scene: '" + path + "' is not valid JSON: " + e.what());
  }
  const Reader r(path);
  SceneManifest m;
  m.schema_version = r.String(doc, "schema_version", "");
  if (m.schema_version.substr(0, 2) != std::string(kSceneManifestSchemaVersion).substr(0, 2)) {
    r.Fail("schema_version",
           "is " + m.schema_version + "; expected " + kSceneManifestSchemaVersion +
               " (re-run eogs prepare)");
  }
  if (doc.contains("eogs_version") && doc["eogs_version"].is_string()) {
    m.eogs_version = doc["eogs_version"].get<std::string>();
  }
  const json& crs = r.At(doc, "crs", "");
  m.frame.epsg = r.Int(crs, "epsg", "crs.");
  m.frame.utm_zone = r.Int(crs, "utm_zone", "crs.");
  m.frame.north = r.String(crs, "hemisphere", "crs.") == "N";
  const json& frame = r.At(doc, "frame", "");
  m.frame.center_utm = r.Vector3(frame, "center_utm", "frame.");
  m.frame.scale_m = r.Number(frame, "scale_m", "frame.");
  if (!(m.frame.scale_m > 0)) r.Fail("frame.scale_m", "must be > 0");
  m.frame.min_world = r.Vector3(frame, "min_world", "frame.");
  m.frame.max_world = r.Vector3(frame, "max_world", "frame.");
  const json& hr = r.At(doc, "height_range", "");
  m.height_range.min_m = r.Number(hr, "min_m", "height_range.");
  m.height_range.max_m = r.Number(hr, "max_m", "height_range.");
  if (!(m.height_range.max_m > m.height_range.min_m)) {
    r.Fail("height_range.max_m", "must be greater than height_range.min_m");
  }
  m.height_range.method = r.String(hr, "method", "height_range.");
  m.height_range.num_points = r.Int(hr, "num_points", "height_range.");
  m.height_range.low_percentile = r.Number(hr, "low_percentile", "height_range.");
  m.height_range.high_percentile = r.Number(hr, "high_percentile", "height_range.");
  m.height_range.margin_m = r.Number(hr, "margin_m", "height_range.");
  // Manifests of 1.x before the relief-dependent top margin: the same margin above and below.
  m.height_range.top_margin_m = hr.contains("top_margin_m")
                                    ? r.Number(hr, "top_margin_m", "height_range.")
                                    : m.height_range.margin_m;
  const json& grid = r.At(doc, "affine_fit_grid", "");
  if (!grid.is_array() || grid.size() != 3) r.Fail("affine_fit_grid", "must be 3 integers");
  for (int i = 0; i < 3; ++i) m.affine_fit_grid[i] = grid[i].get<int>();
  const json& views = r.At(doc, "views", "");
  if (!views.is_array() || views.empty()) r.Fail("views", "must be a non-empty array");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const json& jv = views[i];
    const std::string w = "views[" + std::to_string(i) + "].";
    ManifestView v;
    v.name = r.String(jv, "name", w);
    v.image_path = r.String(jv, "image", w);
    v.width = r.Int(jv, "width", w);
    v.height = r.Int(jv, "height", w);
    v.bands = r.Int(jv, "bands", w);
    v.bit_depth = r.Int(jv, "bit_depth", w);
    v.rpc_source = r.String(jv, "rpc_source", w);
    v.rpc_path = r.String(jv, "rpc_path", w);
    v.rpc = r.Rpc(jv, w);
    const json& sun = r.At(jv, "sun", w);
    v.sun.azimuth_deg = r.Number(sun, "azimuth_deg", w + "sun.");
    v.sun.elevation_deg = r.Number(sun, "elevation_deg", w + "sun.");
    v.sun.source = r.String(sun, "source", w + "sun.");
    v.acquisition_time = r.String(jv, "acquisition_time", w);
    v.split = r.String(jv, "split", w);
    if (v.split != "train" && v.split != "test" && v.split != "unused") {
      r.Fail(w + "split", "is '" + v.split + "'; expected train, test or unused");
    }
    v.camera = r.Camera(jv, "camera", w);
    const json& res = r.At(jv, "fit_residual_px", w);
    v.fit_residual.rms_px = r.Number(res, "rms", w + "fit_residual_px.");
    v.fit_residual.max_px = r.Number(res, "max", w + "fit_residual_px.");
    v.sun_camera = r.Camera(jv, "sun_camera", w);
    v.sun_direction_world = r.Vector3(jv, "sun_direction_world", w);
    if (jv.contains("pointing_correction_px")) {
      const json& p = jv["pointing_correction_px"];
      const std::string pw = w + "pointing_correction_px.";
      v.pointing_correction = PointingCorrection{r.Number(p, "col", pw),
                                                 r.Number(p, "row", pw),
                                                 r.Number(p, "residual_px", pw),
                                                 r.Int(p, "num_tie_points", pw)};
    }
    m.views.push_back(std::move(v));
  }
  m.nadir = r.Camera(doc, "nadir", "");
  return m;
}

}  // namespace eogs::io
