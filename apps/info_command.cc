// `eogs info IMAGE... [--json]`: what eogs sees in each image (like gdalinfo): size, bands, bit
// depth, RPC and its source, sun angles, acquisition time, footprint, pixel validity.
#include "command.h"
#include "commands.h"
#include "output_options.h"

#include "io/image_info.h"
#include "io/rpc_io.h"
#include "util/atomic_file.h"
#include "util/error.h"

#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace eogs::app {
namespace {

constexpr const char* kInfoHelp =
    R"(Inputs: a raster GDAL reads (NITF with RPC00B, GeoTIFF with RPC tags, any raster
with an .RPB or _RPC.TXT sidecar) or a per-image JSON of the DFC2019 research layout.

How a research JSON is tied to an image:
  * IMAGE ending in .json: the JSON is read, its 'img' names the raster, looked for
    beside the JSON, then in ../images/; the JSON's 'rpc' is the camera.
  * IMAGE a raster: the JSON is --metadata-json FILE, else DIR/<stem>.json with
    --metadata-dir DIR, else (unless --no-auto-metadata) <dir>/<stem>.json or
    <dir>/../rpc_raw/<stem>.json when its 'img' is the raster's file name. It only
    supplies what the raster lacks: sun angles, acquisition time, and the RPC when
    GDAL finds none. Its 'img' must name the raster.

Priorities:
  RPC:  --rpc FILE > the JSON given as IMAGE > GDAL "RPC" domain (sidecar, NITF TRE,
        GeoTIFF tags) > metadata JSON.
  Sun:  --sun-az/--sun-el > NITF USE00A TRE > DigitalGlobe .IMD/.XML sidecar > JSON.
  Time: NITF IDATIM > .IMD/.XML sidecar > JSON.
Bit depth: 8 for Byte; for 16-bit data GDAL's NBITS, else NITF ABPP, else the data
range (max DN <= 2047: 11 bits; 16 with --no-pixel-scan).
Footprint: the outer image corners localised through the RPC at its HEIGHT_OFF.
Validity: every pixel is read (a truncated file is an error; --no-pixel-scan reads
only the first and last rows); a pixel is empty when all its bands are nodata (or 0).
Exit codes: 0 ok, 2 bad input (the message names the file and the field).)";

std::string Shown(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

class InfoCommand : public Command {
 public:
  const char* Name() const override { return "info"; }
  const char* Description() const override {
    return "Report what eogs sees in each image: size, bands, bit depth, RPC (and its source), "
           "sun angles, acquisition time, footprint, validity";
  }

  void AddArgs(CLI::App& app) override {
    app.footer(kInfoHelp);
    app.add_option("IMAGE", inputs_, "Rasters or research-layout JSONs")->required();
    app.add_flag("--json", json_, "Print one JSON document (schema_version, images[])");
    app.add_option("-o,--output", output_, "Write the JSON document to FILE (atomically)")
        ->type_name("FILE");
    app.add_option("--sun-az", sun_az_, "Sun azimuth, degrees clockwise from north, [0, 360)")
        ->type_name("DEG");
    app.add_option("--sun-el", sun_el_, "Sun elevation, degrees, (0, 90]")->type_name("DEG");
    app.add_option("--rpc",
                   options_.rpc_file,
                   "RPC file replacing the image's (.RPB, _RPC.TXT or JSON); one IMAGE only")
        ->type_name("FILE");
    app.add_option("--metadata-json",
                   options_.metadata_json,
                   "Research JSON of a raster IMAGE; one IMAGE only")
        ->type_name("FILE");
    app.add_option("--metadata-dir",
                   options_.metadata_dir,
                   "Folder of research JSONs named <image stem>.json")
        ->type_name("DIR");
    app.add_flag("--no-auto-metadata", no_auto_, "Do not look for a JSON beside the image");
    AddOverwriteFlag(app, &overwrite_);
    app.add_flag("--no-pixel-scan",
                 no_scan_,
                 "Read only the first and last rows (fast on large images; no validity counts)");
  }

  int Run(const GlobalOptions& global) override {
    CheckArguments();
    CheckOutputPath("info", "-o", output_, overwrite_);
    options_.auto_metadata_json = !no_auto_;
    options_.scan_pixels = !no_scan_;
    options_.sun_azimuth_deg = sun_az_;
    options_.sun_elevation_deg = sun_el_;
    std::vector<io::ImageInfo> infos;
    for (const auto& input : inputs_) infos.push_back(io::ReadImageInfo(input, options_));
    if (!output_.empty()) {
      util::WriteFileAtomically(output_, io::ImageInfoJson(infos));
    } else if (json_) {
      std::fputs(io::ImageInfoJson(infos).c_str(), stdout);
    } else {
      for (const auto& info : infos) PrintText(info);
    }
    if (!global.quiet) {
      for (const auto& info : infos) {
        for (const auto& w : info.warnings) {
          std::fprintf(stderr, "Warning: %s [%s]\n", w.c_str(), info.path.c_str());
        }
      }
    }
    return 0;
  }

 private:
  void CheckArguments() const {
    if (sun_az_.has_value() != sun_el_.has_value()) {
      throw ConfigError(std::string("info: a sun angle given alone; expected both --sun-az and "
                                    "--sun-el (") +
                        (sun_az_ ? "--sun-el" : "--sun-az") + "=<missing>)");
    }
    if (sun_el_ && !(*sun_el_ > 0 && *sun_el_ <= 90)) {
      throw ConfigError("info: sun elevation out of range; expected (0, 90] degrees (--sun-el=" +
                        Shown(*sun_el_) + ")");
    }
    if (sun_az_ && !(*sun_az_ >= 0 && *sun_az_ < 360)) {
      throw ConfigError("info: sun azimuth out of range; expected [0, 360) degrees (--sun-az=" +
                        Shown(*sun_az_) + ")");
    }
    for (const auto& [flag, value] :
         {std::pair<const char*, const std::string*>{"--rpc", &options_.rpc_file},
          {"--metadata-json", &options_.metadata_json}}) {
      if (!value->empty() && inputs_.size() != 1) {
        throw ConfigError(std::string("info: ") + flag +
                          " describes one image; expected exactly one IMAGE (IMAGE count=" +
                          std::to_string(inputs_.size()) + ")");
      }
    }
  }

  static void PrintText(const io::ImageInfo& info) {
    std::printf("Image: %s\n", info.path.c_str());
    if (info.input != info.path) std::printf("Input: %s\n", info.input.c_str());
    std::printf("Driver: %s\n", info.driver.c_str());
    if (!info.metadata_json.empty()) std::printf("Metadata JSON: %s\n", info.metadata_json.c_str());
    std::printf("Size is %d, %d\n", info.width, info.height);
    std::printf("Bands: %d, Type=%s, bit depth %d (%s)\n",
                info.band_count,
                info.data_type.c_str(),
                info.bit_depth.bits,
                info.bit_depth.source.c_str());
    const auto& r = info.rpc;
    std::printf("RPC: %s [%s]\n", info.rpc_source.c_str(), info.rpc_file.c_str());
    std::printf("  LINE_OFF=%.10g SAMP_OFF=%.10g LAT_OFF=%.10g LONG_OFF=%.10g HEIGHT_OFF=%.10g\n",
                r.line_off,
                r.samp_off,
                r.lat_off,
                r.long_off,
                r.height_off);
    std::printf(
        "  LINE_SCALE=%.10g SAMP_SCALE=%.10g LAT_SCALE=%.10g LONG_SCALE=%.10g HEIGHT_SCALE=%.10g\n",
        r.line_scale,
        r.samp_scale,
        r.lat_scale,
        r.long_scale,
        r.height_scale);
    if (info.sun) {
      std::printf("Sun: azimuth %.4g deg, elevation %.4g deg (%s%s%s)\n",
                  info.sun->angles.azimuth_deg,
                  info.sun->angles.elevation_deg,
                  info.sun->angles.source.c_str(),
                  info.sun->file.empty() ? "" : " ",
                  info.sun->file.c_str());
    } else {
      std::printf("Sun: unknown\n");
    }
    if (info.acquisition_time) {
      std::printf("Acquired: %s (%s %s)\n",
                  info.acquisition_time->iso8601.c_str(),
                  info.acquisition_time->source.c_str(),
                  info.acquisition_time->file.c_str());
    } else {
      std::printf("Acquired: unknown\n");
    }
    if (!info.footprint.lon_lat_deg.empty()) {
      std::printf("Footprint (lon, lat in degrees; image corners at h=%.6g m, %s):\n",
                  info.footprint.height_m,
                  info.footprint.method.c_str());
      const char* names[] = {"Upper Left ", "Upper Right", "Lower Right", "Lower Left "};
      for (std::size_t i = 0; i < info.footprint.lon_lat_deg.size(); ++i) {
        std::printf("  %s (%.8f, %.8f)\n",
                    names[i],
                    info.footprint.lon_lat_deg[i].x(),
                    info.footprint.lon_lat_deg[i].y());
      }
    }
    const auto& v = info.validity;
    if (v.scanned) {
      std::printf(
          "Validity: %.2f %% of %lld pixels valid (%lld empty, %lld non-finite samples), "
          "DN %g..%g\n",
          100.0 * v.valid_fraction(),
          static_cast<long long>(v.pixel_count),
          static_cast<long long>(v.empty_count),
          static_cast<long long>(v.nonfinite_count),
          v.min_dn,
          v.max_dn);
    }
  }

  std::vector<std::string> inputs_;
  bool json_ = false;
  bool overwrite_ = false;
  bool no_auto_ = false;
  bool no_scan_ = false;
  std::string output_;
  std::optional<double> sun_az_;
  std::optional<double> sun_el_;
  io::ImageInfoOptions options_;
};

}  // namespace

std::unique_ptr<Command> MakeInfoCommand() { return std::make_unique<InfoCommand>(); }

}  // namespace eogs::app
