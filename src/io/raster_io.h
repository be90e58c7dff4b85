// Georeferenced product rasters (DSMs, error maps, masks): read any GDAL raster as Float32 planes
// with nodata turned into NaN, write Float32 GeoTIFF (COG layout by default) atomically, and
// resample a raster onto another grid with GDAL's warper (reprojecting when the CRSs differ).
// Georeferencing follows GDAL: geotransform (x0, dx/dcol, dx/drow, y0, dy/dcol, dy/drow) maps the
// top-left CORNER of pixel (col, row) = (0, 0) (pixel-is-area) to CRS coordinates.
#pragma once

#include "util/image.h"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace eogs::io {

// A raster with its georeferencing. Missing cells are NaN in `data`.
struct GeoRaster {
  util::ImageF data;  // [bands, height, width]
  // GDAL order: x = gt[0] + col*gt[1] + row*gt[2], y = gt[3] + col*gt[4] + row*gt[5], for the
  // pixel corner (col, row). Meaningful only when has_geotransform.
  std::array<double, 6> geotransform = {0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  bool has_geotransform = false;
  std::string crs_wkt;           // WKT of the horizontal CRS; "" = no CRS
  int epsg = 0;                  // EPSG code of crs_wkt when identified, 0 otherwise
  bool has_file_nodata = false;  // the file declared a nodata value (cells equal to it -> NaN)
  double file_nodata = 0.0;      // that value, as declared
  std::vector<std::string> band_descriptions;   // [bands] ("" = none)
  std::vector<std::string> band_units;          // [bands] e.g. "metre" ("" = none)
  std::map<std::string, std::string> metadata;  // default-domain key/values

  int bands() const { return data.channels(); }
  int height() const { return data.height(); }
  int width() const { return data.width(); }
};

// Reads every band of `path` as Float32 (Float64 files are converted after the nodata test, so a
// Float64 nodata value is matched exactly). Throws InputError when the file cannot be opened.
GeoRaster ReadGeoRaster(const std::string& path);

struct WriteGeoRasterOptions {
  bool cloud_optimized = true;  // true: GDAL's COG driver (tiled 256, DEFLATE, predictor 3,
                                // average overviews down to one tile); false: GTiff driver
                                // (tiled 256, DEFLATE, predictor 3, no overviews)
  // GDAL creation options "KEY=VALUE" of the chosen driver (as gdal_translate -co), applied
  // after the defaults above so that they override them. Checked by WriteGeoRaster.
  std::vector<std::string> creation_options;
  bool compute_statistics = true;  // exact per-band min/max/mean/stddev in the file's metadata
                                   // (STATISTICS_*; skipped for a band with no finite cell)
};

// The GDAL driver names WriteGeoRaster accepts for `-of`: "COG" (cloud_optimized) and "GTiff".
// Returns the options for `format` with `creation_options`; throws ConfigError naming `field`
// when the format is another one or a creation option is not KEY=VALUE or unknown to the driver.
WriteGeoRasterOptions MakeWriteGeoRasterOptions(const std::string& format,
                                                const std::vector<std::string>& creation_options,
                                                const std::string& field);

// Writes `raster` as a Float32 GeoTIFF with NaN nodata, its CRS and geotransform,
// AREA_OR_POINT=Area, band descriptions/units, metadata and (by default) statistics. The file is
// written under a temporary name in the same folder and renamed at the end, so `path` is either
// complete or untouched. Throws IoError "io: cannot write '<path>': <reason>".
void WriteGeoRaster(const std::string& path,
                    const GeoRaster& raster,
                    const WriteGeoRasterOptions& options = {});

enum class Resampling { kNearest, kBilinear, kCubic, kAverage };

// Parses "near" / "nearest", "bilinear", "cubic", "average"; throws ConfigError otherwise.
Resampling ParseResampling(const std::string& name);
const char* ResamplingName(Resampling resampling);

// A target pixel grid.
struct RasterGrid {
  int width = 0;
  int height = 0;
  std::array<double, 6> geotransform = {0.0, 1.0, 0.0, 0.0, 0.0, 1.0};  // GDAL order
  std::string crs_wkt;                                                  // "" = no CRS
};

// The grid `raster` lies on.
RasterGrid GridOf(const GeoRaster& raster);

// True when `target` cells are `source` cells shifted by a whole number of pixels (within
// 1e-6 px): same pixel size and orientation, no rotation, and the same CRS (or either has none).
// WarpToGrid then copies cells instead of interpolating.
bool IsCellAligned(const RasterGrid& source, const RasterGrid& target);

// Resamples every band of `source` onto `target` with GDAL's warper: reprojects when both have a
// CRS and they differ (no reprojection when either has none), NaN source cells are nodata, cells
// of the target not covered are NaN. When the grids share CRS, pixel size and orientation and
// their origins differ by a whole number of pixels (within 1e-6 px), the cells are copied exactly
// (what any interpolation would give). The result carries target's georeferencing and source's
// band descriptions, units and metadata. Throws InputError when GDAL cannot relate the two grids
// (e.g. coordinates invalid for the CRS); needs source.has_geotransform.
GeoRaster WarpToGrid(const GeoRaster& source, const RasterGrid& target, Resampling resampling);

// CRS helpers (GDAL/OGR inside; strings outside).
// WKT for a user CRS string ("EPSG:32617", WKT, PROJ string); throws ConfigError naming `field`.
std::string CrsWktFromUserInput(const std::string& text, const std::string& field);
// EPSG code of a WKT CRS when identifiable, else 0.
int EpsgOfCrs(const std::string& crs_wkt);
// True when the CRS is geographic (degrees).
bool IsGeographicCrs(const std::string& crs_wkt);
// True when both WKTs describe the same CRS (false when either is empty).
bool IsSameCrs(const std::string& a_wkt, const std::string& b_wkt);
// Short human name: "EPSG:32617" or the CRS name, "none" when empty.
std::string CrsLabel(const std::string& crs_wkt);

// Axis-aligned extent {min_x, min_y, max_x, max_y} of `grid` in its own CRS.
std::array<double, 4> GridBounds(const RasterGrid& grid);
// The extent of `grid` transformed into `target_crs_wkt` (densified edges). Throws InputError
// when the coordinates cannot be transformed (e.g. metres given with a geographic CRS).
std::array<double, 4> GridBoundsIn(const RasterGrid& grid, const std::string& target_crs_wkt);

}  // namespace eogs::io
