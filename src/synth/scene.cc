#include "synth/scene.h"

#include "synth/random.h"
#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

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
  // Coordinates of (x, y) in the rectangle's frame (u along the long axis).
  void Local(double x, double y, double* u, double* v) const {
    const double c = std::cos(angle), s = std::sin(angle);
    *u = (x - cx) * c + (y - cy) * s;
    *v = -(x - cx) * s + (y - cy) * c;
  }
  double Radius() const { return std::hypot(half_u, half_v); }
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

  // The marker sits in the south-west quarter of the square, with a dark border of half its size
  // and a flat reserved zone around it; its edges fall on cell boundaries.
  void PlaceMarker() {
    const double c = o_.cell_m;
    // At most a fifth of the scene, so small scenes keep room around it.
    const double size = std::round(std::min(o_.marker_size_m, 0.2 * o_.size_m) / c) * c;
    const double west = std::round(0.12 * o_.size_m / c) * c;
    const double south = std::round(0.12 * o_.size_m / c) * c;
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
        const double t =
            Texture(0x6A, x, y, 0.25) * (1 + 0.15 * ValueNoise(o_.seed ^ 0x6B, x, y, 25));
        SetAlbedo(row,
                  col,
                  {static_cast<float>(0.07 * t),
                   static_cast<float>(0.15 * t),
                   static_cast<float>(0.06 * t)});
        s_.material.at(0, row, col) = static_cast<std::uint8_t>(Material::kGrass);
      }
    }
  }

  // Two roads each way across the domain, 9 m wide, with a dashed centre line.
  void MakeRoads() {
    const double width = 9.0;
    for (int axis = 0; axis < 2; ++axis) {
      for (int k = 0; k < 2; ++k) {
        double pos = 0;
        for (int attempt = 0; attempt < 50; ++attempt) {
          pos = rng_.Uniform(0.2, 0.45) * o_.size_m + k * 0.5 * o_.size_m;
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

  // Rotated rectangular buildings with flat or gable roofs, kept clear of roads, the marker and
  // each other (3 m); the first one is the tallest.
  void MakeBuildings() {
    const double domain = o_.size_m + 2 * o_.domain_margin_m;
    const int attempts = static_cast<int>(400 * (domain * domain) / (350.0 * 350.0));
    static const Rgb kRoofColours[] = {{0.30f, 0.30f, 0.31f},
                                       {0.16f, 0.16f, 0.17f},
                                       {0.55f, 0.55f, 0.53f},
                                       {0.34f, 0.19f, 0.13f},
                                       {0.42f, 0.40f, 0.36f},
                                       {0.22f, 0.25f, 0.30f}};
    for (int a = 0; a < attempts; ++a) {
      Footprint f;
      f.cx = rng_.Uniform(-o_.domain_margin_m + 10, o_.size_m + o_.domain_margin_m - 10);
      f.cy = rng_.Uniform(-o_.domain_margin_m + 10, o_.size_m + o_.domain_margin_m - 10);
      const bool large = rng_.Uniform() < 0.3;
      f.half_u = 0.5 * (large ? rng_.Uniform(25, 45) : rng_.Uniform(9, 22));
      f.half_v = 0.5 * (large ? rng_.Uniform(15, 30) : rng_.Uniform(7, 14));
      f.angle = rng_.Uniform() < 0.5 ? 0.0 : rng_.Uniform(-0.5, 0.5);
      const double r = rng_.Uniform();
      double height = s_.num_buildings == 0 ? o_.max_building_height_m
                      : r < 0.6             ? rng_.Uniform(4, 10)
                      : r < 0.9             ? rng_.Uniform(10, 22)
                                            : rng_.Uniform(22, o_.max_building_height_m);
      const bool gable = height < 15 && rng_.Uniform() < 0.5;
      const double pitch = rng_.Uniform(0.35, 0.6);  // radians
      const Rgb colour = kRoofColours[rng_.Int(0, 5)];
      // Keep buildings (and most of their shadows) off the marker.
      if (std::max(std::abs(f.cx - marker_x_), std::abs(f.cy - marker_y_)) - f.Radius() <
          marker_reserve_ + 15.0)
        continue;
      if (!IsFree(f, 3.0)) continue;
      // Base on the lowest ground under the footprint, like a building on a levelled pad.
      double base = 1e9;
      ForEachCell(f, 0.0, [&](int row, int col, double, double) {
        base = std::min(base, static_cast<double>(s_.ground_m.at(0, row, col)));
      });
      const double ridge = std::min(std::tan(pitch) * f.half_v, 6.0);
      ForEachCell(f, 0.0, [&](int row, int col, double, double v) {
        double h = base + height;
        if (gable) h += ridge * (1.0 - std::abs(v) / f.half_v);
        const double x = X(col), y = Y(row);
        s_.height_m.at(0, row, col) = static_cast<float>(h);
        const double t = Texture(0x30 + s_.num_buildings, x, y, 0.08);
        SetAlbedo(row,
                  col,
                  {static_cast<float>(colour.r * t),
                   static_cast<float>(colour.g * t),
                   static_cast<float>(colour.b * t)});
        s_.material.at(0, row, col) = static_cast<std::uint8_t>(Material::kRoof);
        s_.class_code.at(0, row, col) = kClassBuilding;
        occupied_.at(0, row, col) = 2;
      });
      ++s_.num_buildings;
    }
  }

  template <typename Fn>
  void ForEachCell(const Footprint& f, double grow, Fn fn) const {
    const double rad = f.Radius() + grow;
    const int c0 = std::max(0, Col(f.cx - rad)), c1 = std::min(s_.cols - 1, Col(f.cx + rad));
    const int r0 = std::max(0, Row(f.cy + rad)), r1 = std::min(s_.rows - 1, Row(f.cy - rad));
    for (int row = r0; row <= r1; ++row) {
      for (int col = c0; col <= c1; ++col) {
        double u, v;
        f.Local(X(col), Y(row), &u, &v);
        if (std::abs(u) <= f.half_u + grow && std::abs(v) <= f.half_v + grow) fn(row, col, u, v);
      }
    }
  }

  bool IsFree(const Footprint& f, double clearance) const {
    bool free = true;
    ForEachCell(f, clearance, [&](int row, int col, double, double) {
      if (occupied_.at(0, row, col) != 0) free = false;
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
      if (std::max(std::abs(cx - marker_x_), std::abs(cy - marker_y_)) - radius <
          marker_reserve_ + 15.0)
        continue;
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
