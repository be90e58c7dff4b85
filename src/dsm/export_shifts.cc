#include "dsm/export_shifts.h"

#include "dsm/run_manifest.h"
#include "flow/image_shift.h"
#include "train/training_scene.h"
#include "util/error.h"

#include <map>
#include <memory>

namespace eogs::dsm {

ExportShiftSource ExportShiftSourceFor(const std::string& name,
                                       const train::TrainedRun& run,
                                       const std::string& field) {
  if (name == "none") return ExportShiftSource::kNone;
  if (name == "flow") return ExportShiftSource::kFlow;
  if (name == "training") return ExportShiftSource::kTraining;
  if (name == "auto") {
    return run.options.flow_estimator == "none" ? ExportShiftSource::kNone
                                                : ExportShiftSource::kFlow;
  }
  throw ConfigError("dsm: unknown view shift source '" + name +
                    "'; expected auto, none, flow or training (" + field + "=" + name + ")");
}

void ConfigureExportShifts(const train::TrainedRun& run,
                           ExportShiftSource source,
                           ViewAltitudeOptions* views) {
  if (source == ExportShiftSource::kNone) return;
  if (source == ExportShiftSource::kTraining) {
    views->shifts.clear();
    for (std::size_t i = 0; i < run.view_names.size() && i < run.flow_shifts.size(); ++i) {
      const train::ViewFlowShift& s = run.flow_shifts[i];
      if (s.iteration > 0) views->shifts[run.view_names[i]] = PixelShift{s.dx_px, s.dy_px};
    }
    return;
  }
  // The observations as training saw them (same mode, scaling and PAN formula), at the full
  // resolution of the exported renders.
  train::TrainOptions observation_options = run.options;
  observation_options.image_downsample = 1;
  auto scene = std::make_shared<const train::TrainingScene>(
      train::LoadTrainingScene(RunManifest(run, "dsm"), observation_options));
  flow::ShiftOptions options;
  if (run.options.flow_estimator != "none") {
    options.estimator = *flow::ShiftEstimatorFromName(run.options.flow_estimator);
  }
  options.dis_preset =
      flow::DisPresetFromName(run.options.flow_dis_preset).value_or(flow::DisPreset::kMedium);
  options.reduction = flow::ShiftReductionFromName(run.options.flow_reduction)
                          .value_or(flow::ShiftReduction::kMedian);
  views->estimate_shift = [scene, options](const io::ManifestView& view,
                                           const train::AppearanceRender& render) {
    for (const train::TrainingView& v : scene->views) {
      if (v.name != view.name) continue;
      // Applied whatever its size (the reference warns above the training gate).
      const flow::ImageShift shift = flow::EstimateImageShift(v.target, render.shaded, options);
      return PixelShift{shift.dx_px, shift.dy_px};
    }
    return PixelShift{};
  };
}

}  // namespace eogs::dsm
