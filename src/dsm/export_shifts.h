// Where the per-view image shifts of the fusion export come from (METHOD §6.7): the reference
// recomputes, for every training view, the flow shift Δ̄ between the observation and the final
// render with appearance and shadows, and applies it whatever its size (observation(p) ≈
// render(p + Δ̄), flow/image_shift.h), so that each view's altitude map lands in that view's own
// RPC frame.
#pragma once

#include "dsm/view_altitude_maps.h"
#include "train/trained_run.h"

#include <string>

namespace eogs::dsm {

enum class ExportShiftSource {
  kNone,      // zero shifts (or those of a shifts file)
  kFlow,      // recomputed at export with the run's flow estimator (DIS when the run had none)
  kTraining,  // the last shift training estimated for each view (cameras.json flow_shift_px)
};

// "none", "flow", "training"; "auto" = flow for a run trained with the flow correction, none
// otherwise. Throws ConfigError naming `field` for another name.
ExportShiftSource ExportShiftSourceFor(const std::string& name,
                                       const train::TrainedRun& run,
                                       const std::string& field);

// Sets views->estimate_shift (kFlow) or views->shifts (kTraining) for `run`; kNone leaves
// *views as it is. kFlow loads the training views' observations with the run's scaling.
void ConfigureExportShifts(const train::TrainedRun& run,
                           ExportShiftSource source,
                           ViewAltitudeOptions* views);

}  // namespace eogs::dsm
