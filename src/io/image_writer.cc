#include "io/image_writer.h"

#include "io/gdal_raii.h"
#include "util/atomic_file.h"
#include "util/check.h"
#include "util/error.h"

#include <cpl_conv.h>
#include <cpl_string.h>
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::string CoefficientList(const std::array<double, 20>& c) {
  std::string text;
  for (double v : c) {
    if (!text.empty()) text.push_back(' ');
    text.append(Format("%.15g", v));
  }
  return text;
}

// The RPC as GDAL "RPC" metadata domain items (GDAL's names and layout).
CPLStringList RpcMetadata(const camera::RpcCoefficients& rpc) {
  CPLStringList md;
  const std::pair<const char*, double> scalars[] = {{"LINE_OFF", rpc.line_off},
                                                    {"SAMP_OFF", rpc.samp_off},
                                                    {"LAT_OFF", rpc.lat_off},
                                                    {"LONG_OFF", rpc.long_off},
                                                    {"HEIGHT_OFF", rpc.height_off},
                                                    {"LINE_SCALE", rpc.line_scale},
                                                    {"SAMP_SCALE", rpc.samp_scale},
                                                    {"LAT_SCALE", rpc.lat_scale},
                                                    {"LONG_SCALE", rpc.long_scale},
                                                    {"HEIGHT_SCALE", rpc.height_scale}};
  for (const auto& [key, value] : scalars) md.SetNameValue(key, Format("%.15g", value).c_str());
  md.SetNameValue("LINE_NUM_COEFF", CoefficientList(rpc.line_num).c_str());
  md.SetNameValue("LINE_DEN_COEFF", CoefficientList(rpc.line_den).c_str());
  md.SetNameValue("SAMP_NUM_COEFF", CoefficientList(rpc.samp_num).c_str());
  md.SetNameValue("SAMP_DEN_COEFF", CoefficientList(rpc.samp_den).c_str());
  if (std::isfinite(rpc.min_long) && std::isfinite(rpc.max_long) && std::isfinite(rpc.min_lat) &&
      std::isfinite(rpc.max_lat)) {
    md.SetNameValue("MIN_LONG", Format("%.15g", rpc.min_long).c_str());
    md.SetNameValue("MAX_LONG", Format("%.15g", rpc.max_long).c_str());
    md.SetNameValue("MIN_LAT", Format("%.15g", rpc.min_lat).c_str());
    md.SetNameValue("MAX_LAT", Format("%.15g", rpc.max_lat).c_str());
  }
  md.SetNameValue("ERR_BIAS", "-1");
  md.SetNameValue("ERR_RAND", "-1");
  return md;
}

// "YYYY-MM-DDThh:mm:ss[.f]Z" -> "YYYYMMDDhhmmss" (NITF IDATIM); throws InputError otherwise.
// "YYYY-MM-DDThh:mm:ss[.f]Z" printed with `format` (six %02d/%04d fields in order).
std::string ReformatTime(const std::string& iso, const char* format) {
  int y, mo, d, h, mi, s;
  if (std::sscanf(iso.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d", &y, &mo, &d, &h, &mi, &s) != 6) {
    throw InputError(
        "io: bad acquisition time; expected ISO 8601 UTC YYYY-MM-DDThh:mm:ssZ "
        "(acquisition_time_utc=" +
        iso + ")");
  }
  char text[48];
  std::snprintf(text, sizeof text, format, y, mo, d, h, mi, s);
  return text;
}

std::string CompactTime(const std::string& iso) {
  return ReformatTime(iso, "%04d%02d%02d%02d%02d%02d");
}

std::string Use00aText(const Use00aValues& u, int rows) {
  char text[160];
  const double sun_az = std::min(359.9, std::max(0.0, u.sun_azimuth_deg));
  std::snprintf(
      text,
      sizeof text,
      "%03d%05.1f %05d       %05.2f%+06.2f%12s%15s%4s %3s  00%05d%03d%06d%6s%6s%+05.1f%05.1f",
      std::clamp(u.angle_to_north_deg, 0, 359),
      std::min(999.9, u.mean_gsd_m / 0.0254),
      std::clamp(u.dynamic_range, 0, 99999),
      std::clamp(u.obliquity_deg, 0.0, 90.0),
      0.0,
      "",
      "",
      "",
      "",
      0,
      1,
      std::min(rows, 999999),
      "",
      "",
      u.sun_elevation_deg,
      sun_az);
  const std::string s = text;
  EOGS_CHECK_EQ(s.size(), 107u) << "USE00A length";
  return s;
}

// Builds an in-memory dataset with the pixels and the RPC domain.
DatasetPtr MemoryDataset(const util::Image<std::uint16_t>& image,
                         const camera::RpcCoefficients& rpc) {
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  if (mem == nullptr) throw IoError("io: GDAL has no MEM driver");
  DatasetPtr ds(
      mem->Create("", image.width(), image.height(), image.channels(), GDT_UInt16, nullptr));
  if (!ds) throw IoError("io: cannot create an in-memory raster");
  for (int b = 0; b < image.channels(); ++b) {
    GDALRasterBand* band = ds->GetRasterBand(b + 1);
    if (band->RasterIO(GF_Write,
                       0,
                       0,
                       image.width(),
                       image.height(),
                       const_cast<std::uint16_t*>(image.plane(b)),
                       image.width(),
                       image.height(),
                       GDT_UInt16,
                       0,
                       0,
                       nullptr) != CE_None)
      throw IoError("io: cannot fill an in-memory raster");
    if (image.channels() == 3)
      band->SetColorInterpretation(static_cast<GDALColorInterp>(GCI_RedBand + b));
  }
  CPLStringList md = RpcMetadata(rpc);
  ds->SetMetadata(md.List(), "RPC");
  return ds;
}

// CreateCopy to a temporary name beside `path`, then rename. PAM (.aux.xml) is off so that no
// sidecar carries metadata the file itself does not.
void CopyAtomically(GDALDataset* source,
                    const char* driver_name,
                    const std::string& path,
                    const CPLStringList& options) {
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(driver_name);
  if (driver == nullptr) throw IoError(std::string("io: GDAL has no ") + driver_name + " driver");
  const std::string temporary = util::TemporaryPathFor(path);
  ScopedGdalErrorCapture capture;
  {
    CPLConfigOptionSetter no_pam("GDAL_PAM_ENABLED", "NO", false);
    DatasetPtr written(
        driver->CreateCopy(temporary.c_str(), source, FALSE, options.List(), nullptr, nullptr));
    bool ok = written != nullptr;
    written.reset();  // GDALClose writes the remaining blocks; failures land in `capture`
    if (!ok || !capture.last_error().empty()) {
      std::error_code ec;
      fs::remove(temporary, ec);
      throw IoError("io: cannot write '" + path + "': " + capture.last_error());
    }
  }
  util::CommitTemporary(temporary, path);
}

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::abs(b));
}

// Reads back the RPC GDAL finds in `path` and compares it with what was meant to be written.
void RequireRpcRoundTrip(const std::string& path, const camera::RpcCoefficients& rpc) {
  DatasetPtr ds = OpenRaster(path);
  GDALRPCInfoV2 read{};
  char** md = ds->GetMetadata("RPC");
  if (md == nullptr || !GDALExtractRPCInfoV2(md, &read))
    throw IoError("io: cannot write '" + path + "': GDAL does not read back the RPC it was given");
  std::vector<std::pair<std::string, std::pair<double, double>>> fields = {
      {"LINE_OFF", {read.dfLINE_OFF, rpc.line_off}},
      {"SAMP_OFF", {read.dfSAMP_OFF, rpc.samp_off}},
      {"LAT_OFF", {read.dfLAT_OFF, rpc.lat_off}},
      {"LONG_OFF", {read.dfLONG_OFF, rpc.long_off}},
      {"HEIGHT_OFF", {read.dfHEIGHT_OFF, rpc.height_off}},
      {"LINE_SCALE", {read.dfLINE_SCALE, rpc.line_scale}},
      {"SAMP_SCALE", {read.dfSAMP_SCALE, rpc.samp_scale}},
      {"LAT_SCALE", {read.dfLAT_SCALE, rpc.lat_scale}},
      {"LONG_SCALE", {read.dfLONG_SCALE, rpc.long_scale}},
      {"HEIGHT_SCALE", {read.dfHEIGHT_SCALE, rpc.height_scale}}};
  for (int k = 0; k < 20; ++k) {
    const std::string n = std::to_string(k + 1);
    fields.push_back({"LINE_NUM_COEFF_" + n, {read.adfLINE_NUM_COEFF[k], rpc.line_num[k]}});
    fields.push_back({"LINE_DEN_COEFF_" + n, {read.adfLINE_DEN_COEFF[k], rpc.line_den[k]}});
    fields.push_back({"SAMP_NUM_COEFF_" + n, {read.adfSAMP_NUM_COEFF[k], rpc.samp_num[k]}});
    fields.push_back({"SAMP_DEN_COEFF_" + n, {read.adfSAMP_DEN_COEFF[k], rpc.samp_den[k]}});
  }
  for (const auto& [name, values] : fields) {
    // The TRE keeps 7 significant digits of a coefficient; offsets and scales must be exact.
    const bool coefficient = name.find("COEFF") != std::string::npos;
    const double tolerance = coefficient ? 5e-7 * std::abs(values.second) + 1e-12 : 1e-9;
    if (RelativeDifference(values.first, values.second) > tolerance) {
      std::error_code ec;
      fs::remove(path, ec);
      throw InputError(
          "io: the RPC00B TRE cannot hold the RPC; expected values in the TRE's "
          "fixed-width formats (" +
          name + "=" + Format("%.15g", values.second) + ", read back " +
          Format("%.15g", values.first) + ") [" + path + "]");
    }
  }
}

std::string ImdTime(const std::string& iso) {
  // DigitalGlobe writes microseconds: 2015-01-01T12:00:00.000000Z.
  return ReformatTime(iso, "%04d-%02d-%02dT%02d:%02d:%02d.000000Z");
}

}  // namespace

void WriteNitfWithRpc(const std::string& path,
                      const util::Image<std::uint16_t>& image,
                      const camera::RpcCoefficients& rpc,
                      const SatelliteImageWriteOptions& options) {
  DatasetPtr source = MemoryDataset(image, rpc);
  CPLStringList co;
  co.SetNameValue("ABPP", std::to_string(options.significant_bits).c_str());
  co.SetNameValue("IREP", image.channels() == 3 ? "RGB" : "MONO");
  if (!options.acquisition_time_utc.empty())
    co.SetNameValue("IDATIM", CompactTime(options.acquisition_time_utc).c_str());
  if (!options.image_id.empty()) co.SetNameValue("IID2", options.image_id.substr(0, 80).c_str());
  if (options.use00a)
    co.AddString(("TRE=USE00A=" + Use00aText(*options.use00a, image.height())).c_str());
  CopyAtomically(source.get(), "NITF", path, co);
  RequireRpcRoundTrip(path, rpc);
}

void WriteGeoTiffWithRpc(const std::string& path,
                         const util::Image<std::uint16_t>& image,
                         const camera::RpcCoefficients& rpc,
                         const SatelliteImageWriteOptions& options) {
  DatasetPtr source = MemoryDataset(image, rpc);
  if (!options.acquisition_time_utc.empty()) {
    source->SetMetadataItem("NITF_IDATIM", CompactTime(options.acquisition_time_utc).c_str());
    source->SetMetadataItem(
        "TIFFTAG_DATETIME",
        ReformatTime(options.acquisition_time_utc, "%04d:%02d:%02d %02d:%02d:%02d").c_str());
  }
  if (!options.image_id.empty())
    source->SetMetadataItem("TIFFTAG_IMAGEDESCRIPTION", options.image_id.c_str());
  CPLStringList co;
  co.SetNameValue("TILED", "YES");
  co.SetNameValue("COMPRESS", "DEFLATE");
  co.SetNameValue("NBITS", std::to_string(options.significant_bits).c_str());
  if (image.channels() == 3) co.SetNameValue("PHOTOMETRIC", "RGB");
  CopyAtomically(source.get(), "GTiff", path, co);
  RequireRpcRoundTrip(path, rpc);
}

std::string FormatImd(const ImdSidecar& m) {
  auto f = [](double v, const char* format = "%.1f") { return Format(format, v); };
  std::string t;
  t += "version = \"28.4\";\n";
  t += "generationTime = " + ImdTime(m.generation_time_utc) + ";\n";
  t += "productOrderId = \"SYNTHETIC_01_P001\";\n";
  t += "imageDescriptor = \"Basic1B\";\n";
  t += "bandId = \"" + m.band_id + "\";\n";
  t += "panSharpenAlgorithm = \"None\";\n";
  t += "numRows = " + std::to_string(m.num_rows) + ";\n";
  t += "numColumns = " + std::to_string(m.num_columns) + ";\n";
  t += "productLevel = \"LV1B\";\n";
  t += "productType = \"Basic\";\n";
  t += "numberOfLooks = 1;\n";
  t += "radiometricLevel = \"Corrected\";\n";
  t += "bitsPerPixel = " + std::to_string(m.bits_per_pixel) + ";\n";
  t += "compressionType = \"None\";\n";
  t += "BEGIN_GROUP = IMAGE_1\n";
  t += "\tsatId = \"" + m.satellite_id + "\";\n";
  t += "\tmode = \"FullSwath\";\n";
  t += "\tscanDirection = \"Forward\";\n";
  t += "\tfirstLineTime = " + ImdTime(m.first_line_time_utc) + ";\n";
  t += "\tavgLineRate = " + f(m.avg_line_rate_hz, "%.2f") + ";\n";
  t += "\tmeanCollectedGSD = " + f(m.mean_gsd_m, "%.3f") + ";\n";
  t += "\tmeanSunAz = " + f(m.mean_sun_azimuth_deg) + ";\n";
  t += "\tmeanSunEl = " + f(m.mean_sun_elevation_deg) + ";\n";
  t += "\tmeanSatAz = " + f(m.mean_satellite_azimuth_deg) + ";\n";
  t += "\tmeanSatEl = " + f(m.mean_satellite_elevation_deg) + ";\n";
  t += "\tmeanOffNadirViewAngle = " + f(m.mean_off_nadir_deg) + ";\n";
  t += "\tcloudCover = 0.000;\n";
  t += "END_GROUP = IMAGE_1\n";
  t += "END;\n";
  return t;
}

void WriteImd(const std::string& path, const ImdSidecar& imd) {
  util::WriteFileAtomically(path, FormatImd(imd));
}

void WritePng8(const std::string& path, const util::Image<std::uint8_t>& image) {
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  if (mem == nullptr) throw IoError("io: GDAL has no MEM driver");
  DatasetPtr ds(mem->Create("", image.width(), image.height(), 1, GDT_Byte, nullptr));
  if (!ds || ds->GetRasterBand(1)->RasterIO(GF_Write,
                                            0,
                                            0,
                                            image.width(),
                                            image.height(),
                                            const_cast<std::uint8_t*>(image.plane(0)),
                                            image.width(),
                                            image.height(),
                                            GDT_Byte,
                                            0,
                                            0,
                                            nullptr) != CE_None)
    throw IoError("io: cannot write '" + path + "': in-memory raster failed");
  CopyAtomically(ds.get(), "PNG", path, CPLStringList());
}

}  // namespace eogs::io
