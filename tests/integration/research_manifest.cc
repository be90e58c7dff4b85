#include "research_manifest.h"

#include "camera/affine_fit.h"
#include "camera/scene_frame.h"
#include "camera/sun_camera.h"
#include "io/dataset_json.h"

#include <algorithm>
#include <fstream>
#include <set>

namespace eogs::test {
namespace {

std::set<std::string> ReadList(const std::filesystem::path& path) {
  std::set<std::string> names;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.size() > 5 && line.substr(line.size() - 5) == ".json") line.resize(line.size() - 5);
    if (!line.empty()) names.insert(line);
  }
  return names;
}

}  // namespace

io::SceneManifest MakeResearchManifest(const std::filesystem::path& dir,
                                       const std::string& rpc_folder,
                                       double min_height_m,
                                       double max_height_m,
                                       int bands,
                                       int bit_depth) {
  const auto train = ReadList(dir / "train.txt");
  const auto test = ReadList(dir / "test.txt");
  std::vector<std::filesystem::path> jsons;
  for (const auto& e : std::filesystem::directory_iterator(dir / rpc_folder))
    if (e.path().extension() == ".json") jsons.push_back(e.path());
  std::sort(jsons.begin(), jsons.end());
  std::vector<io::DatasetJson> metas;
  std::vector<camera::RpcView> rpc_views;
  for (const auto& p : jsons) {
    metas.push_back(io::ReadDatasetJson(p.string()));
    rpc_views.push_back(
        {camera::RpcModel(*metas.back().rpc), metas.back().width, metas.back().height});
  }
  const camera::SceneFrame frame = camera::BuildSceneFrame(rpc_views, min_height_m, max_height_m);
  io::SceneManifest m;
  m.frame.utm_zone = frame.zone.zone;
  m.frame.north = frame.zone.north;
  m.frame.epsg = frame.zone.Epsg();
  m.frame.center_utm = frame.center_utm;
  m.frame.scale_m = frame.scale_m;
  m.frame.min_world = frame.min_world;
  m.frame.max_world = frame.max_world;
  m.height_range.min_m = min_height_m;
  m.height_range.max_m = max_height_m;
  m.height_range.method = "truth_benchmark";
  for (std::size_t i = 0; i < metas.size(); ++i) {
    const io::DatasetJson& meta = metas[i];
    io::ManifestView v;
    v.name = jsons[i].stem().string();
    v.image_path = io::FindImageForDatasetJson(meta);
    v.width = meta.width;
    v.height = meta.height;
    v.bands = bands;
    v.bit_depth = bit_depth;
    v.rpc_source = "research_json";
    v.rpc_path = jsons[i].string();
    v.rpc = *meta.rpc;
    v.sun.azimuth_deg = *meta.sun_azimuth_deg;
    v.sun.elevation_deg = *meta.sun_elevation_deg;
    v.sun.source = "json";
    v.acquisition_time = meta.acquisition_time.value_or("");
    v.split = train.count(v.name) ? "train" : (test.count(v.name) ? "test" : "unused");
    const camera::AffineFit fit =
        camera::FitAffineCamera(rpc_views[i].rpc, meta.width, meta.height, frame);
    v.camera = fit.camera;
    v.fit_residual.rms_px = fit.report.rms_px;
    v.fit_residual.max_px = fit.report.max_px;
    const camera::SunCamera sun =
        camera::MakeSunCamera(fit.camera, v.sun.azimuth_deg, v.sun.elevation_deg);
    v.sun_camera = sun.camera;
    v.sun_direction_world = sun.direction_world;
    m.views.push_back(std::move(v));
  }
  m.nadir = camera::NadirCamera(frame, metas[0].width, metas[0].height);
  return m;
}

}  // namespace eogs::test
