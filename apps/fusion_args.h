// Command-line options of the TSDF fusion and the mesh cleanup, shared by `eogs dsm --method
// tsdf|mesh` and `eogs mesh` (defaults: METHOD §8 and mesh/mesh_cleanup.h).
#pragma once

#include "dsm/dsm_product.h"
#include "dsm/export_shifts.h"
#include "dsm/view_altitude_maps.h"
#include "util/error.h"

#include <CLI/CLI.hpp>

#include <string>

namespace eogs::app {

class FusionArgs {
 public:
  void Add(CLI::App& app, bool with_cleanup) {
    app.add_option("--voxel-size", options_.tsdf.voxel_m, "TSDF voxel size, metres")
        ->default_val(options_.tsdf.voxel_m);
    app.add_option("--truncation-factor",
                   options_.tsdf.truncation_factor,
                   "TSDF truncation margin in voxels (2 m at 0.5 m voxels)")
        ->default_val(options_.tsdf.truncation_factor);
    app.add_flag(
        "--no-priors", no_priors_, "Skip the TSDF priors (floor, isolated voxels, bottom-up fill)");
    app.add_option("--shifts",
                   shifts_path_,
                   "Per-view image shifts, JSON {\"VIEW\": [du_px, dv_px]}: observation(p) = "
                   "render(p + shift) (default: zero)");
    app.add_option("--view-shifts",
                   view_shifts_,
                   "Where the views' shifts come from: auto (flow for a run trained with the flow "
                   "correction, else none), none, flow (recomputed against the render, METHOD "
                   "6.7) or training (the last shift of training); --shifts FILE overrides auto")
        ->check(CLI::IsMember({"auto", "none", "flow", "training"}))
        ->default_val("auto");
    app.add_option("--shift-mode",
                   shift_mode_,
                   "How shifts apply: warp (resample the altitude map, METHOD 6.7) or offset "
                   "(render with the shift in the camera's affine offset)")
        ->default_val("warp");
    if (!with_cleanup) return;
    mesh::MeshCleanupOptions& c = options_.cleanup;
    app.add_option("--min-component-faces",
                   c.min_component_faces,
                   "Floater threshold: connected components with fewer faces are removed")
        ->default_val(c.min_component_faces);
    app.add_option("--max-hole-edges", c.max_hole_edges, "Largest hole filled, edges (0 = none)")
        ->default_val(c.max_hole_edges);
    app.add_option("--max-hole-area", c.max_hole_area_m2, "Largest hole filled, m2")
        ->default_val(c.max_hole_area_m2);
    app.add_option("--simplify",
                   c.simplify_edge_ratio,
                   "Edge-collapse simplification to this fraction of the edges (1 = off)")
        ->default_val(c.simplify_edge_ratio);
  }

  // Sets the shift source of `options` for `run` (after Resolve, once the run is loaded).
  void ApplyShiftSource(const train::TrainedRun& run, dsm::FusionOptions* options) const {
    if (!shifts_path_.empty() && view_shifts_ == "auto") return;  // the file's shifts
    dsm::ConfigureExportShifts(
        run, dsm::ExportShiftSourceFor(view_shifts_, run, "--view-shifts"), &options->views);
  }

  // The options after parsing (reads the shifts file). Throws ConfigError / InputError.
  dsm::FusionOptions Resolve() {
    options_.tsdf.apply_priors = !no_priors_;
    if (shift_mode_ == "warp") {
      options_.views.shift_mode = dsm::ShiftMode::kWarpAltitude;
    } else if (shift_mode_ == "offset") {
      options_.views.shift_mode = dsm::ShiftMode::kCameraOffset;
    } else {
      throw ConfigError("unknown shift mode '" + shift_mode_ +
                        "'; expected warp or offset (--shift-mode=" + shift_mode_ + ")");
    }
    if (!shifts_path_.empty()) options_.views.shifts = dsm::ReadViewShifts(shifts_path_);
    options_.Check();
    return options_;
  }

 private:
  dsm::FusionOptions options_;
  bool no_priors_ = false;
  std::string shifts_path_;
  std::string shift_mode_ = "warp";
  std::string view_shifts_ = "auto";
};

}  // namespace eogs::app
