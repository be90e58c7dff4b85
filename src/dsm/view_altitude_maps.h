// Per-view altitude maps of a trained run for the TSDF (METHOD §8.1, §6.7): every training view
// of the run's scene manifest rendered through its own affine camera (the manifest's camera,
// pointing correction included) with the export background (METHOD §3.3: altitude = the run's
// min altitude, opacity 0) at the view's raster size, optionally shifted by the view's image
// shift Δ = (du, dv) pixels. Δ follows the flow convention of METHOD §6.3–6.4: the observation
// satisfies gt(p) ≈ render(p + Δ), so the shifted map alt'(p) = alt(p + Δ) is aligned with the
// observation and is fused with the view's original camera, which places the view's geometry in
// the view's own RPC frame (METHOD §6.7). Zero shifts fuse the model's common frame.
#pragma once

#include "fusion/range_image.h"
#include "io/scene_manifest.h"
#include "train/trained_run.h"
#include "util/image.h"
#include "util/progress.h"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace eogs::dsm {

// Image shift of one view, pixels (columns, rows): gt(p) ≈ render(p + (du, dv)).
struct PixelShift {
  double du_px = 0;
  double dv_px = 0;
};

// How a shift reaches the altitude map. Both give the same map away from the borders.
enum class ShiftMode {
  // METHOD §6.7: render through the view's camera, then alt'(p) = alt(p + Δ) by bilinear
  // resampling with border padding (samples outside the raster take the nearest edge pixel).
  kWarpAltitude,
  // Render through the camera with the shift written into its affine offset,
  // b_u −= 2·du/W, b_v −= 2·dv/H (METHOD §6.6: the projection moves by −Δ, so the render is
  // already aligned with the observation; exact, no resampling, no border padding).
  kCameraOffset,
};

// Estimates a view's shift from its render (the hook for the flow estimator, flow::
// EstimateImageShift against the view's observation). `render` is the view rendered through its
// unshifted camera with the view's appearance and sun shadows (RenderWithAppearance).
using ShiftEstimator =
    std::function<PixelShift(const io::ManifestView& view, const train::AppearanceRender& render)>;

struct ViewAltitudeOptions {
  ShiftMode shift_mode = ShiftMode::kWarpAltitude;
  // Known shifts by view name; views not listed get zero (ignored when `estimate_shift` is set).
  std::map<std::string, PixelShift> shifts;
  // When set, called once per training view; its result replaces `shifts`.
  ShiftEstimator estimate_shift;
  // Keep each view's colour render (colour correction, no shadow) for mesh colouring.
  bool keep_colour = false;

  // Throws ConfigError naming the field for a non-finite shift.
  void Check() const;
};

struct ViewAltitudeMap {
  std::string view_name;
  fusion::AltitudeView view;  // shifted altitude [1, H, W] metres, the view's manifest camera
  PixelShift shift;           // as applied
  util::ImageF colour;        // [d, H, W] when keep_colour (aligned like the altitude), else empty
};

// out(c, y, x) = image(c, y + dv, x + du), bilinear between pixel centres, border padding.
util::ImageF ShiftImage(const util::ImageF& image, const PixelShift& shift);

// The camera whose render is the shifted render: b_u −= 2·du/W, b_v −= 2·dv/H.
camera::AffineCamera ShiftedCamera(const camera::AffineCamera& camera, const PixelShift& shift);

// Reads per-view shifts from a JSON file {"VIEW_NAME": [du_px, dv_px], ...} (or
// {"shifts": {...}}). Throws InputError naming the file and the key on a malformed entry.
std::map<std::string, PixelShift> ReadViewShifts(const std::string& path);

// One map per training view of `run` (run.view_names order). Throws InputError naming
// train_report.json when the run's scene manifest is missing, or the manifest when a training
// view is not in it; ConfigError for bad options. Progress: one step per view.
std::vector<ViewAltitudeMap> RenderViewAltitudeMaps(
    const train::TrainedRun& run,
    const ViewAltitudeOptions& options,
    const util::ProgressFn& progress = util::NoProgress());

}  // namespace eogs::dsm
