// `eogs render`: one camera of a trained run (a training or test view of the scene manifest, or
// the nadir camera) rendered with its appearance (METHOD §3.3 export background, §3.6: a training
// view's own colour correction and in-shadow factor, the training average for any other view)
// and its sun (the view's sun direction; the nadir camera takes the first view's, METHOD §1.6),
// as rasters ready to write: the shaded image, the altitude, the shadow factor and the opacity.
// View renders are in pixel space (no georeferencing); the nadir render is turned north-up and
// georeferenced on its footprint in the scene's UTM zone.
#pragma once

#include "io/raster_io.h"
#include "train/trained_run.h"
#include "util/image.h"

#include <array>
#include <cstdint>
#include <string>

namespace eogs::dsm {

inline constexpr const char* kNadirViewName = "nadir";

struct RenderedRunView {
  std::string view_name;   // as asked ("nadir" or a manifest view name)
  std::string split;       // "train", "test", "unused" or "virtual" (nadir)
  std::string appearance;  // "training view" or "test average"
  train::AppearanceRender render;
  // Georeferencing of every product (nadir only): north-up grid in the scene's UTM zone.
  bool georeferenced = false;
  std::array<double, 6> geotransform = {0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  int epsg = 0;
};

// Renders `view_name` ("nadir" or the name of a manifest view) of `run`. Throws InputError
// naming the view and listing the available ones when it is unknown, or naming train_report.json
// when the run's scene manifest is missing.
RenderedRunView RenderRunView(const train::TrainedRun& run, const std::string& view_name);

// One product of a render as a Float32 raster ([C, H, W]), north-up and georeferenced for the
// nadir. `what` is "image" (shaded colour), "altitude" (metres), "shadow" or "opacity".
// Throws ConfigError for another `what`.
io::GeoRaster ProductRaster(const RenderedRunView& view, const std::string& what);

// Writes bands of `raster` scaled from [0, 1] to 8 bits (values clamped, NaN -> 0) as a PNG,
// atomically. 1 or 3 bands. Throws IoError.
void WritePng8Bit(const std::string& path, const io::GeoRaster& raster);

}  // namespace eogs::dsm
