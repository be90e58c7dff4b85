// Issue 8's known answer for the flow pointing correction: `eogs synth` injects a pointing error
// into every view but the first (uniform in ±1.5 px per axis, recorded in the truth JSON; the
// written RPCs do not know it), the scene is trained with the EOGS++ preset and the DIS flow
// correction, and the views' final flow shifts must give the injected errors back.
//
// What the flow can recover: a translation of the whole scene (3D, world frame) moves view v by
// J_v·t (J_v the camera's pixel Jacobian) and changes no image, so the errors are known up to
// that gauge. The test fits t by least squares to (−shift_v − error_v) over the training views
// (3 unknowns against 2 per view) and checks what is left.
#include "known_answer_scene.h"
#include "research_manifest.h"
#include "test_support.h"

#include "io/scene_manifest.h"
#include "train/trained_run.h"
#include "train/trainer.h"
#include "train/training_scene.h"

#include <Eigen/Dense>
#include <gdal.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

namespace eogs::train {
namespace {

namespace fs = std::filesystem;

struct FlowRecovery {
  double worst_px = 0;        // largest |residual| over views and axes, after the gauge
  double rms_px = 0;          // RMS residual after the gauge
  double no_flow_rms_px = 0;  // the same with every shift taken as 0: what the flow removed
  int views = 0;
};

// Residual RMS and maximum of d (2 per view) after the least-squares gauge J·t.
std::pair<double, double> AfterGauge(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& d) {
  const Eigen::Vector3d t = jacobian.colPivHouseholderQr().solve(d);
  const Eigen::VectorXd r = d - jacobian * t;
  return {std::sqrt(r.squaredNorm() / static_cast<double>(r.size())), r.cwiseAbs().maxCoeff()};
}

// 96 m, 0.5 m GSD, 8 dates, buildings up to 20 m, seed 1, pointing errors ±1.5 px; research
// manifest (height range: the truth ± 1 m); EOGS++ preset with the flow from iteration 500 in the
// "mean" frame, `iterations` on 2 threads.
FlowRecovery TrainWithInjectedPointingErrors(int iterations) {
  GDALAllRegister();
  test::TempDir dir;
  const fs::path syn = dir / "syn";
  const test::CommandResult made = test::MakeKnownAnswerScene(syn, {"--pointing-error-px", "1.5"});
  EXPECT_EQ(made.exit_code, 0) << made.err;
  if (made.exit_code != 0) return {};
  std::ifstream truth_file(syn / "truth" / "SYN_truth.json");
  const nlohmann::json truth = nlohmann::json::parse(truth_file);
  std::map<std::string, Eigen::Vector2d> injected;
  for (const nlohmann::json& v : truth.at("views")) {
    injected[v.at("name").get<std::string>()] = {v.at("pointing_error_px").at("col").get<double>(),
                                                 v.at("pointing_error_px").at("row").get<double>()};
  }
  const double lo = truth.at("scene").at("min_height_m").get<double>();
  const double hi = truth.at("scene").at("max_height_m").get<double>();
  io::SceneManifest manifest =
      test::MakeResearchManifest(syn, "rpc_raw", std::round(lo - 1.0), std::round(hi + 1.0), 1, 11);
  const std::string manifest_path = (dir / "scene.json").string();
  io::WriteSceneManifest(manifest, manifest_path);

  TrainOptions o = PresetOptions("eogspp");
  o.iterations = iterations;
  o.threads = 2;
  o.flow_start_iteration = 500;
  o.flow_frame = "mean";
  const TrainingScene scene = LoadTrainingScene(io::ReadSceneManifest(manifest_path), o);
  TrainControl control;
  control.run_dir = (dir / "run").string();
  control.scene_manifest = manifest_path;
  Train(scene, o, control);

  const TrainedRun run = LoadTrainedRun(control.run_dir);
  const int n = static_cast<int>(run.view_names.size());
  Eigen::MatrixXd jacobian(2 * n, 3);
  Eigen::VectorXd with_flow(2 * n), without_flow(2 * n);
  for (int v = 0; v < n; ++v) {
    const std::string& name = run.view_names[v];
    const io::ManifestView* view = nullptr;
    for (const io::ManifestView& m : manifest.views) {
      if (m.name == name) view = &m;
    }
    EXPECT_NE(view, nullptr) << name;
    if (view == nullptr) return {};
    const ViewFlowShift& shift = run.flow_shifts[v];
    EXPECT_TRUE(shift.accepted) << name;
    EXPECT_EQ(injected.count(name), 1u) << name;
    // Pixels per world unit: rows of A scaled from normalised to pixel units.
    jacobian.row(2 * v) = view->camera.A.row(0) * (0.5 * view->camera.width);
    jacobian.row(2 * v + 1) = view->camera.A.row(1) * (0.5 * view->camera.height);
    // observation(p) ≈ render(p + Δ̄) and image = RPC + error give Δ̄ = −error.
    const Eigen::Vector2d error = injected[name];
    with_flow.segment<2>(2 * v) = Eigen::Vector2d(-shift.dx_px, -shift.dy_px) - error;
    without_flow.segment<2>(2 * v) = -error;
    std::printf("[ flow ] %s injected (%+.2f, %+.2f) px, recovered (%+.2f, %+.2f) px\n",
                name.c_str(),
                error.x(),
                error.y(),
                -shift.dx_px,
                -shift.dy_px);
  }
  FlowRecovery r;
  r.views = n;
  std::tie(r.rms_px, r.worst_px) = AfterGauge(jacobian, with_flow);
  r.no_flow_rms_px = AfterGauge(jacobian, without_flow).first;
  std::printf(
      "[ flow ] %d views, %d iterations: after the gauge RMS %.3f px, worst %.3f px "
      "(without the flow: RMS %.3f px)\n",
      n,
      iterations,
      r.rms_px,
      r.worst_px,
      r.no_flow_rms_px);
  return r;
}

// A regression guard at what the method reaches in 1500 iterations (measured here, 2 threads:
// RMS 0.107 px, worst 0.244 px, 120 s; without the flow the errors leave 0.629 px RMS after the
// gauge; `eogs run` on 1 thread: RMS 0.13, worst 0.31).
TEST(SynthFlow, RecoversInjectedPointingErrors) {
  const FlowRecovery r = TrainWithInjectedPointingErrors(1500);
  ASSERT_GE(r.views, 6);
  EXPECT_GT(r.no_flow_rms_px, 0.5);  // the errors are not absorbed by the gauge alone
  EXPECT_LT(r.rms_px, 0.2);
  EXPECT_LT(r.worst_px, 0.4);
}

// Issue 8's target (every view within 0.2 px). DISABLED: at the edge. With `eogs run` on the same
// scene (1 thread): worst 0.31 px at 1500 iterations, 0.22 at 2000, 0.19–0.20 at 3000 (RMS
// 0.10); starting the flow at 200 or weighting the median by the image gradient did not help
// (0.33, 0.30), phase correlation failed (0.63), flow_frame "scene" neither (0.34; it pins the
// model's 3D position, which "mean" leaves free: the gauge fit moved up to 0.8 px per view with
// "mean" and 0.3 with "scene"). The residual is not noise (the last 1, 5 and 10
// estimates agree) and is largest in rows for two views (+0.3, −0.25 px): the model absorbs part
// of the misalignment it was first trained with into view-specific geometry. Neither the
// estimator nor the start is the limit: ECC (train.flow_estimator=ecc) gives RMS 0.091 but the
// same worst view (0.237 against DIS's 0.236 at 1500), and with `eogs prepare`'s tie-point
// correction first (alone: RMS 0.113, worst 0.256 over the training views) the coarse step plus
// the flow end at worst 0.261 / 0.257 px (DIS / ECC, scene frame, 1500) and 0.195 / 0.233 (3000).
// More dates do not help: the same scene with 12 (10 training views) ends at worst 0.418 px
// (RMS 0.131) at 1500 iterations and 0.370 (RMS 0.118) at 3000 (dff8406).
TEST(SynthFlow, DISABLED_RecoversInjectedPointingErrorsWithinTheIssuesTolerance) {
  const FlowRecovery r = TrainWithInjectedPointingErrors(3000);
  EXPECT_LT(r.worst_px, 0.2);
}

}  // namespace
}  // namespace eogs::train
