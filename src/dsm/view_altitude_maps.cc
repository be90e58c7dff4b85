#include "dsm/view_altitude_maps.h"

#include "dsm/run_manifest.h"
#include "util/error.h"
#include "util/parallel.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

namespace eogs::dsm {

void ViewAltitudeOptions::Check() const {
  for (const auto& [name, shift] : shifts) {
    if (!std::isfinite(shift.du_px) || !std::isfinite(shift.dv_px)) {
      std::ostringstream msg;
      msg << "dsm: the image shift of view '" << name
          << "' is not finite; expected pixels (shift=" << shift.du_px << "," << shift.dv_px << ")";
      throw ConfigError(msg.str());
    }
  }
}

std::map<std::string, PixelShift> ReadViewShifts(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError("dsm: cannot open the shifts file; expected a readable JSON file (--shifts=" +
                     path + ") [" + path + "]");
  }
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("dsm: the shifts file is not JSON: ") + e.what() +
                     "; expected {\"VIEW\": [du_px, dv_px], ...} [" + path + "]");
  }
  if (j.is_object() && j.contains("shifts")) j = j["shifts"];
  if (!j.is_object()) {
    throw InputError(
        "dsm: the shifts file is not an object; expected {\"VIEW\": [du_px, dv_px], ...} [" + path +
        "]");
  }
  std::map<std::string, PixelShift> shifts;
  for (const auto& [name, value] : j.items()) {
    if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number() ||
        !std::isfinite(value[0].get<double>()) || !std::isfinite(value[1].get<double>())) {
      throw InputError("dsm: bad image shift of view '" + name +
                       "'; expected two finite numbers [du_px, dv_px] (" + name + "=" +
                       value.dump() + ") [" + path + "]");
    }
    shifts[name] = PixelShift{value[0].get<double>(), value[1].get<double>()};
  }
  return shifts;
}

util::ImageF ShiftImage(const util::ImageF& image, const PixelShift& shift) {
  const int w = image.width(), h = image.height();
  util::ImageF out(image.channels(), h, w);
  if (image.empty()) return out;
  util::ParallelFor(static_cast<std::size_t>(h), 16, [&](std::size_t begin, std::size_t end) {
    for (int y = static_cast<int>(begin); y < static_cast<int>(end); ++y) {
      // Border padding: the sample position is clamped onto the raster's pixel centres.
      const double sy = std::clamp(y + shift.dv_px, 0.0, h - 1.0);
      const int y0 = std::min(static_cast<int>(sy), h - 1), y1 = std::min(y0 + 1, h - 1);
      const double fy = sy - y0;
      for (int x = 0; x < w; ++x) {
        const double sx = std::clamp(x + shift.du_px, 0.0, w - 1.0);
        const int x0 = std::min(static_cast<int>(sx), w - 1), x1 = std::min(x0 + 1, w - 1);
        const double fx = sx - x0;
        for (int c = 0; c < image.channels(); ++c) {
          const double v = (1 - fy) * ((1 - fx) * image.at(c, y0, x0) + fx * image.at(c, y0, x1)) +
                           fy * ((1 - fx) * image.at(c, y1, x0) + fx * image.at(c, y1, x1));
          out.at(c, y, x) = static_cast<float>(v);
        }
      }
    }
  });
  return out;
}

camera::AffineCamera ShiftedCamera(const camera::AffineCamera& camera, const PixelShift& shift) {
  camera::AffineCamera shifted = camera;
  shifted.b.x() -= 2.0 * shift.du_px / camera.width;
  shifted.b.y() -= 2.0 * shift.dv_px / camera.height;
  return shifted;
}

std::vector<ViewAltitudeMap> RenderViewAltitudeMaps(const train::TrainedRun& run,
                                                    const ViewAltitudeOptions& options,
                                                    const util::ProgressFn& progress) {
  options.Check();
  const io::SceneManifest& manifest = RunManifest(run, "dsm");
  if (run.view_names.empty()) {
    throw InputError("dsm: the run has no training view; expected at least one (views) [" +
                     (std::filesystem::path(run.run_dir) / "cameras.json").string() + "]");
  }
  for (const auto& [name, shift] : options.shifts) {
    if (std::find(run.view_names.begin(), run.view_names.end(), name) == run.view_names.end()) {
      throw ConfigError("dsm: an image shift names '" + name +
                        "', which is not a training view of the run; expected one of its "
                        "training views (shifts." +
                        name + ")");
    }
  }
  std::vector<ViewAltitudeMap> maps;
  maps.reserve(run.view_names.size());
  for (std::size_t k = 0; k < run.view_names.size(); ++k) {
    const std::string& name = run.view_names[k];
    if (progress && !progress(static_cast<double>(k) / run.view_names.size(), name)) {
      throw Error("dsm: cancelled");
    }
    const auto it = std::find_if(manifest.views.begin(),
                                 manifest.views.end(),
                                 [&](const io::ManifestView& v) { return v.name == name; });
    if (it == manifest.views.end()) {
      throw InputError("dsm: training view '" + name +
                       "' is not in the scene manifest; expected the manifest the run was "
                       "trained on (views.name=" +
                       name + ") [" + run.scene_manifest_path + "]");
    }
    const io::ManifestView& view = *it;
    const train::ViewAppearance& appearance = run.AppearanceFor(name);
    ViewAltitudeMap map;
    map.view_name = name;
    map.view.camera = view.camera;
    std::optional<train::AppearanceRender> render;
    if (options.estimate_shift) {
      // The estimator compares against the observation, which carries cast shadows.
      render = train::RenderWithAppearance(run, view.camera, view.sun_direction_world, appearance);
      map.shift = options.estimate_shift(view, *render);
    } else if (const auto s = options.shifts.find(name); s != options.shifts.end()) {
      map.shift = s->second;
    }
    if (!std::isfinite(map.shift.du_px) || !std::isfinite(map.shift.dv_px)) {
      throw NumericError("dsm: the estimated image shift of view '" + name + "' is not finite");
    }
    const bool shifted = map.shift.du_px != 0 || map.shift.dv_px != 0;
    if (options.shift_mode == ShiftMode::kCameraOffset && shifted) {
      render = train::RenderWithAppearance(
          run, ShiftedCamera(view.camera, map.shift), std::nullopt, appearance);
      map.view.altitude_m = std::move(render->altitude_m);
      if (options.keep_colour) map.colour = std::move(render->shaded);
    } else {
      if (!render || options.keep_colour) {
        // Colour without cast shadows for the mesh; the altitude does not depend on the sun.
        render = train::RenderWithAppearance(run, view.camera, std::nullopt, appearance);
      }
      map.view.altitude_m =
          shifted ? ShiftImage(render->altitude_m, map.shift) : std::move(render->altitude_m);
      if (options.keep_colour) {
        map.colour = shifted ? ShiftImage(render->shaded, map.shift) : std::move(render->shaded);
      }
    }
    maps.push_back(std::move(map));
  }
  if (progress) progress(1.0, "views rendered");
  return maps;
}

}  // namespace eogs::dsm
