#include "jax_views.h"

#include "test_support.h"

#include <gdal.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace eogs::camera::test {

RpcCoefficients CoefficientsFromGdal(const GDALRPCInfoV2& info) {
  RpcCoefficients rpc;
  rpc.line_off = info.dfLINE_OFF;
  rpc.samp_off = info.dfSAMP_OFF;
  rpc.lat_off = info.dfLAT_OFF;
  rpc.long_off = info.dfLONG_OFF;
  rpc.height_off = info.dfHEIGHT_OFF;
  rpc.line_scale = info.dfLINE_SCALE;
  rpc.samp_scale = info.dfSAMP_SCALE;
  rpc.lat_scale = info.dfLAT_SCALE;
  rpc.long_scale = info.dfLONG_SCALE;
  rpc.height_scale = info.dfHEIGHT_SCALE;
  std::copy_n(info.adfLINE_NUM_COEFF, 20, rpc.line_num.begin());
  std::copy_n(info.adfLINE_DEN_COEFF, 20, rpc.line_den.begin());
  std::copy_n(info.adfSAMP_NUM_COEFF, 20, rpc.samp_num.begin());
  std::copy_n(info.adfSAMP_DEN_COEFF, 20, rpc.samp_den.begin());
  rpc.min_long = info.dfMIN_LONG;
  rpc.min_lat = info.dfMIN_LAT;
  rpc.max_long = info.dfMAX_LONG;
  rpc.max_lat = info.dfMAX_LAT;
  return rpc;
}

namespace {

std::vector<JaxView> LoadJaxViews() {
  namespace fs = std::filesystem;
  std::vector<JaxView> views;
  const fs::path dir = eogs::test::Jax068Dir();
  if (dir.empty()) return views;
  GDALAllRegister();
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(dir / "images")) {
    if (entry.path().extension() == ".tif") images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  for (const fs::path& image : images) {
    JaxView view;
    view.name = image.stem().string();
    GDALDatasetH dataset = GDALOpen(image.c_str(), GA_ReadOnly);
    if (dataset == nullptr) throw std::runtime_error("cannot open " + image.string());
    view.width = GDALGetRasterXSize(dataset);
    view.height = GDALGetRasterYSize(dataset);
    const bool ok = GDALExtractRPCInfoV2(GDALGetMetadata(dataset, "RPC"), &view.gdal_rpc) != 0;
    GDALClose(dataset);
    if (!ok) throw std::runtime_error("no RPC in " + image.string());
    view.rpc = CoefficientsFromGdal(view.gdal_rpc);
    std::ifstream json_file(dir / "rpc_raw" / (view.name + ".json"));
    const nlohmann::json json = nlohmann::json::parse(json_file);
    view.sun_azimuth_deg = std::stod(json.at("sun_azimuth").get<std::string>());
    view.sun_elevation_deg = std::stod(json.at("sun_elevation").get<std::string>());
    views.push_back(view);
  }
  return views;
}

}  // namespace

const std::vector<JaxView>& JaxViews() {
  static const std::vector<JaxView> views = LoadJaxViews();
  return views;
}

std::vector<RpcView> JaxRpcViews() {
  std::vector<RpcView> views;
  for (const JaxView& view : JaxViews()) {
    views.push_back(RpcView{RpcModel(view.rpc), view.width, view.height});
  }
  return views;
}

}  // namespace eogs::camera::test
