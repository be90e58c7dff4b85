// Test helpers for the io suites: GDAL's own reading of a raster's RPC (the reference eogs must
// match) and small rasters made with GDAL's command-line tools.
#pragma once

#include "test_support.h"

#include <gdal.h>
#include <gdal_alg.h>
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <string>

namespace eogs::test {

// The eogs binary registers GDAL's drivers in main(); test binaries do it here, once.
class GdalEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { GDALAllRegister(); }
};
inline ::testing::Environment* const kGdalEnvironment =
    ::testing::AddGlobalTestEnvironment(new GdalEnvironment);

// GDAL's RPC of `path` through GDALExtractRPCInfoV2 (independent of eogs' parser).
inline GDALRPCInfoV2 GdalRpc(const std::filesystem::path& path) {
  GDALAllRegister();
  GDALRPCInfoV2 info{};
  GDALDatasetH dataset = GDALOpen(path.c_str(), GA_ReadOnly);
  EXPECT_NE(dataset, nullptr) << path;
  if (dataset == nullptr) return info;
  EXPECT_TRUE(GDALExtractRPCInfoV2(GDALGetMetadata(dataset, "RPC"), &info)) << path;
  GDALClose(dataset);
  return info;
}

// A w×h GeoTIFF of `type` filled with `value`, made by gdal_create; extra creation options.
inline void MakeRaster(const std::filesystem::path& path,
                       int width,
                       int height,
                       int bands,
                       const std::string& type = "Byte",
                       double value = 0,
                       const std::string& extra = "") {
  const auto r =
      RunShell("gdal_create -q -of GTiff -outsize " + std::to_string(width) + " " +
               std::to_string(height) + " -bands " + std::to_string(bands) + " -ot " + type +
               " -burn " + std::to_string(value) + " " + extra + " '" + path.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A 107-byte USE00A TRE (STDI-0002 field widths) with the given sun angles, for
// `gdal_translate -of NITF -co TRE=USE00A=...`.
inline std::string Use00aTre(const std::string& sun_el, const std::string& sun_az) {
  // ANGLE_TO_NORTH(3) MEAN_GSD(5) rsv(1) DYNAMIC_RANGE(5) rsv(7) OBL_ANG(5) ROLL_ANG(6) rsv(37)
  // N_REF(2) REV_NUM(5) N_SEG(3) MAX_LP_SEG(6) rsv(12) SUN_EL(5) SUN_AZ(5)
  std::string tre = "270021.3002047" + std::string(7, ' ') + "18.26+05.00" + std::string(37, ' ') +
                    "0012345001000001" + std::string(12, ' ');
  tre += sun_el + sun_az;
  EXPECT_EQ(tre.size(), 107u);
  return tre;
}

inline std::filesystem::path RpcSamplesDir() { return DataDir() / "rpc_samples"; }

}  // namespace eogs::test
