#include "synth/scene.h"

#include "synth/random.h"
#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

namespace eogs::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string FormatValue(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

void Require(bool ok, const std::string& field, double value, const std::string& expected) {
  if (!ok) {
    throw ConfigError("synth: invalid scene option; expected " + expected + " (" + field + "=" +
                      FormatValue(value) + ")");
  }
}

struct Rgb {
  float r, g, b;
};

// A rotated rectangle: centre, half sizes along its own axes, rotation (radians, from east).
struct Footprint {
  double cx, cy, half_u, half_v, angle;
  // Half sides of the axis-aligned bounding box (east, north).
  double HalfExtentX() const {
    return std::abs(std::cos(angle)) * half_u + std::abs(std::sin(angle)) * half_v;
  }
  double HalfExtentY() const {
    return std::abs(std::sin(angle)) * half_u + std::abs(std::cos(angle)) * half_v;
  }
};

class SceneBuilder {
 public:
  explicit SceneBuilder(const SceneOptions& o) : o_(o), rng_(HashCombine(o.seed, 0x5CE7E)) {
    s_.options = o;
    s_.cell_m = o.cell_m;
    const int n_square = static_cast<int>(std::lround(o.size_m / o.cell_m));
    const int n_margin = static_cast<int>(std::lround(o.domain_margin_m / o.cell_m));
    s_.cols = s_.rows = n_square + 2 * n_margin;
    s_.west_m = o.origin_easting_m - n_margin * o.cell_m;
    s_.north_m = o.origin_northing_m + (n_square + n_margin) * o.cell_m;
    s_.height_m = util::ImageF(1, s_.rows, s_.cols);
    s_.ground_m = util::ImageF(1, s_.rows, s_.cols);
    s_.albedo = util::ImageF(3, s_.rows, s_.cols);
    s_.material = util::Image<std::uint8_t>(1, s_.rows, s_.cols);
    s_.class_code = util::Image<std::uint8_t>(1, s_.rows, s_.cols, kClassGround);
    occupied_ = util::Image<std::uint8_t>(1, s_.rows, s_.cols, 0);
  }

  Scene Build() {
    PlaceMarker();
    MakeTerrain();
    MakeRoads();
    MakeParkingLots();
    MakeBuildings();
    MakeTrees();
    PaintMarker();
    float lo = s_.height_m.data()[0], hi = lo;
    for (float h : s_.height_m.data()) lo = std::min(lo, h), hi = std::max(hi, h);
    s_.min_height_m = lo;
    s_.max_height_m = hi;
    return std::move(s_);
  }

 private:
  double X(int col) const { return s_.EastingOfCol(col) - o_.origin_easting_m; }
  double Y(int row) const { return s_.NorthingOfRow(row) - o_.origin_northing_m; }
  int Col(double x) const {
    return static_cast<int>(std::floor(s_.ColOfEasting(x + o_.origin_easting_m) + 0.5));
  }
  int Row(double y) const {
    return static_cast<int>(std::floor(s_.RowOfNorthing(y + o_.origin_northing_m) + 0.5));
  }

  void SetAlbedo(int row, int col, Rgb c) {
    s_.albedo.at(0, row, col) = c.r;
    s_.albedo.at(1, row, col) = c.g;
    s_.albedo.at(2, row, col) = c.b;
  }
  // Texture factor around 1 from two octaves of value noise (x, y in metres).
  double Texture(std::uint64_t salt, double x, double y, double amplitude) const {
    return 1.0 + amplitude * (0.6 * ValueNoise(o_.seed ^ salt, x, y, 3.0) +
                              0.4 * ValueNoise(o_.seed ^ (salt + 1), x, y, 0.6));
  }

  // The marker sits in the south-east corner of the square (north-east in the southern
  // hemisphere), with a dark border of half its size and a flat reserved zone around it; its
  // edges fall on cell boundaries. Late-morning shadows point away from that corner, so the rest
  // of the square can be built up (ClearOfMarker).
  void PlaceMarker() {
    const double c = o_.cell_m;
    // At most a fifth of the scene, so small scenes keep room around it.
    const double size = std::round(std::min(o_.marker_size_m, 0.2 * o_.size_m) / c) * c;
    // The reserved zone (half side `size` around the centre) touches the square's edges.
    const double west = std::round((o_.size_m - 1.5 * size) / c) * c;
    const double south = std::round((o_.utm_north ? 0.5 * size : o_.size_m - 1.5 * size) / c) * c;
    s_.marker.west_m = o_.origin_easting_m + west;
    s_.marker.east_m = s_.marker.west_m + size;
    s_.marker.south_m = o_.origin_northing_m + south;
    s_.marker.north_m = s_.marker.south_m + size;
    s_.marker.bright_albedo = 0.85f;
    s_.marker.dark_albedo = 0.04f;
    marker_x_ = west + 0.5 * size;
    marker_y_ = south + 0.5 * size;
    marker_reserve_ = size;  // half side of the reserved (flat, empty) zone
    for (int row = 0; row < s_.rows; ++row)
      for (int col = 0; col < s_.cols; ++col)
        if (std::abs(X(col) - marker_x_) < marker_reserve_ + 3 &&
            std::abs(Y(row) - marker_y_) < marker_reserve_ + 3)
          occupied_.at(0, row, col) = 1;
  }

  double RawTerrain(double x, double y) const {
    const double a = o_.terrain_relief_m;
    return o_.ground_height_m + a * (0.5 * std::sin(2 * kPi * x / 310.0 + phase_[0]) *
                                         std::cos(2 * kPi * y / 270.0 + phase_[1]) +
                                     0.3 * std::sin(2 * kPi * (x + y) / 190.0 + phase_[2]) +
                                     0.2 * ValueNoise(o_.seed ^ 0x7E, x, y, 60.0));
  }

  void MakeTerrain() {
    for (double& p : phase_) p = rng_.Uniform(0, 2 * kPi);
    s_.marker.height_m = static_cast<float>(RawTerrain(marker_x_, marker_y_));
    for (int row = 0; row < s_.rows; ++row) {
      for (int col = 0; col < s_.cols; ++col) {
        const double x = X(col), y = Y(row);
        // Flat within the reserved zone, blended over 10 m outside it.
        const double d =
            std::max(std::abs(x - marker_x_), std::abs(y - marker_y_)) - marker_reserve_;
        const double w = std::clamp(d / 10.0, 0.0, 1.0);
        const double h = (1 - w) * s_.marker.height_m + w * RawTerrain(x, y);
        s_.ground_m.at(0, row, col) = static_cast<float>(h);
        s_.height_m.at(0, row, col) = static_cast<float>(h);
        // Lawn with worn, dry patches (~9 m across) and a grain at 3 m and 0.6 m: real ground at
        // 0.3-0.5 m GSD has this much texture, and the matching needs it.
        const double t =
            Texture(0x6A, x, y, 0.35) * (1 + 0.15 * ValueNoise(o_.seed ^ 0x6B, x, y, 25));
        const double dry = std::clamp(0.5 + 1.2 * ValueNoise(o_.seed ^ 0x6C, x, y, 9.0), 0.0, 1.0);
        SetAlbedo(row,
                  col,
                  {static_cast<float>((0.07 + 0.13 * dry) * t),
                   static_cast<float>((0.15 + 0.04 * dry) * t),
                   static_cast<float>((0.06 + 0.07 * dry) * t)});
        s_.material.at(0, row, col) = static_cast<std::uint8_t>(Material::kGrass);
      }
    }
  }

  // Roads across the domain each way, 9 m wide, with a dashed centre line: one per ~128 m of the
  // square's side (so a small square is not mostly road).
  void MakeRoads() {
    const double width = 9.0;
    const int per_axis = std::max(1, static_cast<int>(std::lround(o_.size_m / 128.0)));
    const double band = 1.0 / per_axis;
    for (int axis = 0; axis < 2; ++axis) {
      for (int k = 0; k < per_axis; ++k) {
        double pos = 0;
        for (int attempt = 0; attempt < 50; ++attempt) {
          pos = (rng_.Uniform(0.4, 0.9) + k) * band * o_.size_m;
          const double marker_pos = axis == 0 ? marker_y_ : marker_x_;
          if (std::abs(pos - marker_pos) > marker_reserve_ + width) break;
        }
        roads_.push_back({axis, pos, width});
      }
    }
    for (int row = 0; row < s_.rows; ++row) {
      for (int col = 0; col < s_.cols; ++col) {
        const double x = X(col), y = Y(row);
        for (const Road& road : roads_) {
          const double across = (road.axis == 0 ? y : x) - road.pos;
          const double along = road.axis == 0 ? x : y;
          if (std::abs(across) > 0.5 * road.width) continue;
          const double t = Texture(0x40, x, y, 0.12);
          Rgb c{static_cast<float>(0.10 * t),
                static_cast<float>(0.10 * t),
                static_cast<float>(0.11 * t)};
          if (std::abs(across) < 0.08 && std::fmod(std::abs(along), 6.0) < 3.0)
            c = {0.6f, 0.55f, 0.3f};
          SetAlbedo(row, col, c);
          s_.material.at(0, row, col) = static_cast<std::uint8_t>(Material::kRoad);
          occupied_.at(0, row, col) = 1;
        }
      }
    }
  }

  // One parking lot beside each east-west road: a row of 2.5 m x 5 m stalls with white lines.
  void MakeParkingLots() {
    for (const Road& road : roads_) {
      if (road.axis != 0) continue;
      const double y0 = road.pos + 0.5 * road.width;  // lot on the north side of the road
      const double depth = 12.0, length = 45.0;
      const double x0 = rng_.Uniform(0.05, 0.75) * o_.size_m;
      if (std::abs(x0 + 0.5 * length - marker_x_) < marker_reserve_ + 0.5 * length + 4 &&
          std::abs(y0 + 0.5 * depth - marker_y_) < marker_reserve_ + 0.5 * depth + 4)
        continue;
      for (int row = Row(y0 + depth); row <= Row(y0); ++row) {
        for (int col = Col(x0); col <= Col(x0 + length); ++col) {
          if (row < 0 || col < 0 || row >= s_.rows || col >= s_.cols) continue;
          const double x = X(col), y = Y(row);
          const double t = Texture(0x50, x, y, 0.1);
          Rgb c{static_cast<float>(0.14 * t),
                static_cast<float>(0.14 * t),
                static_cast<float>(0.145 * t)};
          const bool line = std::fmod(x - x0, 2.5) < 0.15 && y > y0 + 1.0 && y < y0 + 6.0;
          if (line) c = {0.7f, 0.7f, 0.7f};
          SetAlbedo(row, col, c);
          s_.material.at(0, row, col) = static_cast<std::uint8_t>(Material::kParking);
          occupied_.at(0, row, col) = 1;
        }
      }
      for (double x = x0 + 0.2; x + 2.3 <= x0 + length; x += 2.5) {
        s_.stalls.push_back({o_.origin_easting_m + x + 0.25,
                             o_.origin_easting_m + x + 2.05,
                             o_.origin_northing_m + y0 + 1.3,
                             o_.origin_northing_m + y0 + 5.6});
      }
    }
  }

  // True when an object of bounding half sides (half_x, half_y) and `height` centred at (x, y)
  // (metres from the square's south-west corner) cannot shadow the marker's zone. The generated
  // dates are late-morning passes, so the sun stands between east and south (north in the southern
  // hemisphere) at 32 degrees or more at the default origin's latitude (30.3 N; farther from the
  // equator winter shadows are longer than this allows): shadows point between west and north (west
  // and south) and are at most 1.6 times the height long. An object wholly on the far side of the
  // zone in those directions is always clear; any other needs 3 m plus 1.6 times its height between
  // them.
  bool ClearOfMarker(double x, double y, double half_x, double half_y, double height) const {
    const double zone = marker_reserve_ + 3.0;
    const bool west = x + half_x < marker_x_ - zone;
    const bool beyond =
        o_.utm_north ? y - half_y > marker_y_ + zone : y + half_y < marker_y_ - zone;
    if (west || beyond) return true;
    const double gap =
        std::max(std::abs(x - marker_x_) - half_x, std::abs(y - marker_y_) - half_y) -
        marker_reserve_;
    return gap >= 3.0 + 1.6 * height;
  }

  // Rotated rectangular buildings with flat or gable roofs, kept clear of roads, the marker and
  // each other (2 m), drawn until they cover `building_cover` of the square; the first one is the
  // tallest.
  void MakeBuildings() {
    static const Rgb kRoofColours[] = {{0.30f, 0.30f, 0.31f},
                                       {0.16f, 0.16f, 0.17f},
                                       {0.55f, 0.55f, 0.53f},
                                       {0.34f, 0.19f, 0.13f},
                                       {0.42f, 0.40f, 0.36f},
                                       {0.22f, 0.25f, 0.30f}};
    const double square_cells = (o_.size_m / o_.cell_m) * (o_.size_m / o_.cell_m);
    const double target_cells = o_.building_cover * square_cells;
    // Up to 400 attempts per building the target asks for over the whole domain (footprints
    // average ~380 m^2): enough to reach the packing limit when the target is out of reach.
    const int attempts = static_cast<int>(400 * o_.building_cover *
                                          std::pow(o_.size_m + 2 * o_.domain_margin_m, 2) / 380.0);
    double covered_cells = 0;  // building cells inside the square
    for (int a = 0; a < attempts && covered_cells < target_cells; ++a) {
      Footprint f;
      f.cx = rng_.Uniform(-o_.domain_margin_m + 10, o_.size_m + o_.domain_margin_m - 10);
      f.cy = rng_.Uniform(-o_.domain_margin_m + 10, o_.size_m + o_.domain_margin_m - 10);
      const bool large = rng_.Uniform() < 0.4;
      f.half_u = 0.5 * (large ? rng_.Uniform(25, 45) : rng_.Uniform(9, 22));
      f.half_v = 0.5 * (large ? rng_.Uniform(15, 30) : rng_.Uniform(7, 14));
      f.angle = rng_.Uniform() < 0.5 ? 0.0 : rng_.Uniform(-0.5, 0.5);
      const double r = rng_.Uniform();
      double height = s_.num_buildings == 0 ? o_.max_building_height_m
                      : r < 0.6             ? rng_.Uniform(4, 10)
                      : r < 0.9             ? rng_.Uniform(10, 22)
                                            : rng_.Uniform(22, o_.max_building_height_m);
      height = std::min(height, o_.max_building_height_m);
      const bool gable = height < 15 && rng_.Uniform() < 0.5;
      const double pitch = rng_.Uniform(0.35, 0.6);  // radians
      const Rgb colour = kRoofColours[rng_.Int(0, 5)];
      const double ridge = gable ? std::min(std::tan(pitch) * f.half_v, 6.0) : 0.0;
      // A footprint that does not fit is shrunk (down to ~9 m x 7 m) before it is given up.
      bool fits = false;
      for (int shrink = 0; shrink < 4 && !fits; ++shrink) {
        if (shrink > 0) {
          if (f.half_u * 0.8 < 4.5 || f.half_v * 0.8 < 3.5) break;
          f.half_u *= 0.8;
          f.half_v *= 0.8;
        }
        fits = ClearOfMarker(f.cx, f.cy, f.HalfExtentX(), f.HalfExtentY(), height + ridge) &&
               IsFree(f, 2.0);
      }
      if (!fits) continue;
      // Base on the lowest ground under the footprint, like a building on a levelled pad.
      double base = 1e9;
      ForEachCell(f, 0.0, [&](int row, int col, double, double) {
        base = std::min(base, static_cast<double>(s_.ground_m.at(0, row, col)));
      });
      const double roof_ridge = gable ? std::min(std::tan(pitch) * f.half_v, 6.0) : 0.0;
      const std::vector<RooftopUnit> units =
          gable ? std::vector<RooftopUnit>{} : MakeRooftopUnits(f, s_.num_buildings);
      ForEachCell(f, 0.0, [&](int row, int col, double u, double v) {
        double h = base + height;
        double shade = 1.0;
        if (gable) h += roof_ridge * (1.0 - std::abs(v) / f.half_v);
        for (const RooftopUnit& unit : units) {
          if (std::abs(u - unit.u) <= unit.half_u && std::abs(v - unit.v) <= unit.half_v) {
            h = base + height + unit.height_m;
            shade = unit.albedo_factor;
          }
        }
        const double x = X(col), y = Y(row);
        s_.height_m.at(0, row, col) = static_cast<float>(h);
        const double t = shade * Texture(0x30 + s_.num_buildings, x, y, 0.08);
        SetAlbedo(row,
                  col,
                  {static_cast<float>(colour.r * t),
                   static_cast<float>(colour.g * t),
                   static_cast<float>(colour.b * t)});
        s_.material.at(0, row, col) = static_cast<std::uint8_t>(Material::kRoof);
        s_.class_code.at(0, row, col) = kClassBuilding;
        occupied_.at(0, row, col) = 2;
        if (x >= 0 && x < o_.size_m && y >= 0 && y < o_.size_m) ++covered_cells;
      });
      ++s_.num_buildings;
    }
    s_.building_fraction = covered_cells / square_cells;
  }

  // Flat roofs carry equipment (air-conditioning units, stair and lift housings, skylights) as
  // real ones do: boxes 1.6–4 m wide and 0.5–1.5 m high, one per ~120 m² of roof (1 to 12), at
  // least 1.5 m inside the edge, brighter or darker than the roof. Without them a roof is a
  // uniform slab that gives tie points only at its outline, whose look changes with the view
  // (façades, shadows): prepare then found no tie point on a 40 m tower (128 m, seed 3) where
  // JAX_068's real roofs give clusters of them. Drawn from the building's own stream so that
  // the rest of the scene does not change with them.
  struct RooftopUnit {
    double u = 0, v = 0;            // centre in the footprint's frame, metres
    double half_u = 0, half_v = 0;  // metres
    double height_m = 0;            // above the roof
    double albedo_factor = 1;       // times the roof's albedo
  };
  std::vector<RooftopUnit> MakeRooftopUnits(const Footprint& f, int building) const {
    Rng rng(HashCombine(o_.seed, 0x5200 + static_cast<std::uint64_t>(building)));
    const double inner_u = f.half_u - 1.5, inner_v = f.half_v - 1.5;
    if (inner_u < 1.0 || inner_v < 1.0) return {};
    const double area = 4.0 * f.half_u * f.half_v;
    const int count = std::clamp(static_cast<int>(std::lround(area / 120.0)), 1, 12);
    std::vector<RooftopUnit> units;
    for (int i = 0; i < count; ++i) {
      RooftopUnit unit;
      unit.half_u = std::min(rng.Uniform(0.8, 2.0), inner_u);
      unit.half_v = std::min(rng.Uniform(0.8, 2.0), inner_v);
      unit.u = rng.Uniform(-(inner_u - unit.half_u), inner_u - unit.half_u);
      unit.v = rng.Uniform(-(inner_v - unit.half_v), inner_v - unit.half_v);
      unit.height_m = rng.Uniform(0.5, 1.5);
      unit.albedo_factor = rng.Uniform() < 0.5 ? rng.Uniform(1.5, 2.0) : rng.Uniform(0.45, 0.65);
      units.push_back(unit);
    }
    return units;
  }

  // Calls fn(row, col, u, v) for the cells whose centre lies in the footprint grown by `grow`
  // metres ((u, v): the centre in the footprint's frame, u along half_u, metres); a callback
  // that returns bool stops the walk by returning false.
  template <typename Fn>
  void ForEachCell(const Footprint& f, double grow, Fn fn) const {
    const double ext_x = f.HalfExtentX() + grow, ext_y = f.HalfExtentY() + grow;
    const int c0 = std::max(0, Col(f.cx - ext_x)), c1 = std::min(s_.cols - 1, Col(f.cx + ext_x));
    const int r0 = std::max(0, Row(f.cy + ext_y)), r1 = std::min(s_.rows - 1, Row(f.cy - ext_y));
    const double c = std::cos(f.angle), s = std::sin(f.angle);
    for (int row = r0; row <= r1; ++row) {
      const double dy = Y(row) - f.cy;
      for (int col = c0; col <= c1; ++col) {
        const double dx = X(col) - f.cx;
        const double u = dx * c + dy * s, v = -dx * s + dy * c;
        if (std::abs(u) > f.half_u + grow || std::abs(v) > f.half_v + grow) continue;
        if constexpr (std::is_same_v<decltype(fn(row, col, u, v)), bool>) {
          if (!fn(row, col, u, v)) return;
        } else {
          fn(row, col, u, v);
        }
      }
    }
  }

  bool IsFree(const Footprint& f, double clearance) const {
    bool free = true;
    ForEachCell(f, clearance, [&](int row, int col, double, double) {
      free = occupied_.at(0, row, col) == 0;
      return free;
    });
    return free;
  }

  // Trees on free ground (grass, or overhanging roads): rough ellipsoidal crowns on a trunk.
  void MakeTrees() {
    const double domain = o_.size_m + 2 * o_.domain_margin_m;
    const int attempts = static_cast<int>(260 * (domain * domain) / (350.0 * 350.0));
    for (int a = 0; a < attempts; ++a) {
      const double cx = rng_.Uniform(-o_.domain_margin_m, o_.size_m + o_.domain_margin_m);
      const double cy = rng_.Uniform(-o_.domain_margin_m, o_.size_m + o_.domain_margin_m);
      const double radius = rng_.Uniform(2.0, 5.0);
      const double crown_top = rng_.Uniform(5.0, 14.0);
      const double crown_depth = std::min(crown_top - 1.5, rng_.Uniform(1.2, 1.8) * radius);
      const std::uint64_t tree_seed = rng_.Next();
      if (!ClearOfMarker(cx, cy, radius, radius, crown_top)) continue;
      const int cc = Col(cx), cr = Row(cy);
      if (cc < 0 || cr < 0 || cc >= s_.cols || cr >= s_.rows) continue;
      // The trunk must stand on grass, and no building or marker may be under the crown.
      if (s_.material.at(0, cr, cc) != static_cast<std::uint8_t>(Material::kGrass)) continue;
      Footprint f{cx, cy, radius, radius, 0.0};
      bool blocked = false;
      ForEachCell(f, 1.0, [&](int row, int col, double, double) {
        if (occupied_.at(0, row, col) == 2 || occupied_.at(0, row, col) == 3) blocked = true;
        if (std::abs(X(col) - marker_x_) < marker_reserve_ &&
            std::abs(Y(row) - marker_y_) < marker_reserve_)
          blocked = true;
      });
      if (blocked) continue;
      const double ground = s_.ground_m.at(0, cr, cc);
      const double shade = rng_.Uniform(0.8, 1.2);
      ForEachCell(f, 0.0, [&](int row, int col, double u, double v) {
        const double x = X(col), y = Y(row);
        const double rough = 1.0 + 0.18 * ValueNoise(tree_seed, x, y, 1.2);
        const double q = (u * u + v * v) / (radius * radius * rough * rough);
        if (q >= 1.0) return;
        const double h = ground + crown_top - crown_depth * (1.0 - std::sqrt(1.0 - q)) +
                         0.4 * ValueNoise(tree_seed + 1, x, y, 0.7);
        if (h <= s_.height_m.at(0, row, col)) return;
        s_.height_m.at(0, row, col) = static_cast<float>(h);
        const double t = shade * Texture(tree_seed, x, y, 0.35);
        SetAlbedo(row,
                  col,
                  {static_cast<float>(0.045 * t),
                   static_cast<float>(0.10 * t),
                   static_cast<float>(0.04 * t)});
        s_.material.at(0, row, col) = static_cast<std::uint8_t>(Material::kTree);
        s_.class_code.at(0, row, col) = kClassHighVegetation;
        occupied_.at(0, row, col) = 3;
      });
      ++s_.num_trees;
    }
  }

  void PaintMarker() {
    const CornerMarker& m = s_.marker;
    const double border = 0.5 * (m.east_m - m.west_m);
    for (int row = 0; row < s_.rows; ++row) {
      for (int col = 0; col < s_.cols; ++col) {
        const double e = s_.EastingOfCol(col), n = s_.NorthingOfRow(row);
        const bool in_bright = e > m.west_m && e < m.east_m && n > m.south_m && n < m.north_m;
        const bool in_dark = e > m.west_m - border && e < m.east_m + border &&
                             n > m.south_m - border && n < m.north_m + border;
        if (!in_dark) continue;
        const float a = in_bright ? m.bright_albedo : m.dark_albedo;
        SetAlbedo(row, col, {a, a, a});
        s_.material.at(0, row, col) =
            static_cast<std::uint8_t>(in_bright ? Material::kMarkerBright : Material::kMarkerDark);
      }
    }
  }

  struct Road {
    int axis;    // 0: east-west (constant y), 1: north-south (constant x)
    double pos;  // metres from the square's south / west edge
    double width;
  };

  const SceneOptions& o_;
  Rng rng_;
  Scene s_;
  util::Image<std::uint8_t> occupied_;  // 0 free, 1 road/marker/lot, 2 building, 3 tree
  std::vector<Road> roads_;
  double phase_[3] = {0, 0, 0};
  double marker_x_ = 0, marker_y_ = 0, marker_reserve_ = 0;
};

}  // namespace

void SceneOptions::Check() const {
  Require(size_m >= 32 && size_m <= 1024, "size_m", size_m, "a side in [32, 1024] m");
  Require(cell_m > 0 && cell_m <= 2, "cell_m", cell_m, "a cell in (0, 2] m");
  Require(domain_margin_m >= 0 && domain_margin_m <= 500,
          "domain_margin_m",
          domain_margin_m,
          "a margin in [0, 500] m");
  Require(utm_zone >= 1 && utm_zone <= 60, "utm_zone", utm_zone, "a UTM zone in 1..60");
  Require(terrain_relief_m >= 0 && terrain_relief_m <= 20,
          "terrain_relief_m",
          terrain_relief_m,
          "a relief in [0, 20] m");
  Require(max_building_height_m >= 5 && max_building_height_m <= 200,
          "max_building_height_m",
          max_building_height_m,
          "a height in [5, 200] m");
  Require(building_cover >= 0 && building_cover <= 0.6,
          "building_cover",
          building_cover,
          "a fraction of the area in [0, 0.6]");
  Require(marker_size_m >= 4 * cell_m,
          "marker_size_m",
          marker_size_m,
          "a marker of at least 4 cells (it is capped at 20 % of size_m)");
  Require(std::isfinite(ground_height_m) && std::abs(ground_height_m) < 9000,
          "ground_height_m",
          ground_height_m,
          "a finite height within +-9000 m");
}

Scene GenerateScene(const SceneOptions& options) {
  options.Check();
  return SceneBuilder(options).Build();
}

}  // namespace eogs::synth
