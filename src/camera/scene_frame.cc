#include "camera/scene_frame.h"

#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace eogs::camera {

SceneFrame BuildSceneFrame(const std::vector<RpcView>& views,
                           double min_height_m,
                           double max_height_m) {
  if (!(min_height_m < max_height_m) || !std::isfinite(min_height_m) ||
      !std::isfinite(max_height_m)) {
    std::ostringstream message;
    message << "camera: the scene height range must be finite with min < max (min_height_m="
            << min_height_m << ", max_height_m=" << max_height_m << ")";
    throw ConfigError(message.str());
  }
  if (views.empty()) throw InputError("camera: cannot build a scene frame without views");
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (views[i].width <= 0 || views[i].height <= 0) {
      std::ostringstream message;
      message << "camera: view " << i << " has a non-positive raster size; expected width, height "
              << "> 0 (width=" << views[i].width << ", height=" << views[i].height << ")";
      throw InputError(message.str());
    }
  }

  const std::size_t num_views = views.size();
  Eigen::Matrix2Xd ground(2, 4 * num_views);  // lon, lat of the h = 0 corners
  Eigen::Matrix2Xd box(2, 8 * num_views);     // lon, lat of the h_min / h_max corners
  Eigen::VectorXd box_height(8 * num_views);
  for (std::size_t i = 0; i < num_views; ++i) {
    const RpcView& view = views[i];
    int corner = 0;
    for (const double col : {0.0, view.width - 1.0}) {
      for (const double row : {0.0, view.height - 1.0}) {
        const Eigen::Vector2d col_row(col, row);
        ground.col(4 * i + corner) = view.rpc.Localize(col_row, 0.0);
        box.col(8 * i + 2 * corner) = view.rpc.Localize(col_row, min_height_m);
        box.col(8 * i + 2 * corner + 1) = view.rpc.Localize(col_row, max_height_m);
        box_height(8 * i + 2 * corner) = min_height_m;
        box_height(8 * i + 2 * corner + 1) = max_height_m;
        ++corner;
      }
    }
  }

  SceneFrame frame;
  const Eigen::Vector2d mean_lon_lat = ground.rowwise().mean();
  frame.zone = UtmZoneOf(mean_lon_lat(0), mean_lon_lat(1));
  frame.min_height_m = min_height_m;
  frame.max_height_m = max_height_m;
  const UtmProjection projection(frame.zone);
  projection.UtmFromLonLatInPlace(&ground);
  projection.UtmFromLonLatInPlace(&box);

  frame.center_utm << ground.rowwise().mean(), 0.0;
  double scale_m = 0.0;
  for (Eigen::Index k = 0; k < box.cols(); ++k) {
    const Eigen::Vector3d vertex(box(0, k), box(1, k), box_height(k));
    scale_m = std::max(scale_m, (vertex - frame.center_utm).norm());
  }
  frame.scale_m = scale_m;
  frame.min_world.setConstant(std::numeric_limits<double>::infinity());
  frame.max_world.setConstant(-std::numeric_limits<double>::infinity());
  for (Eigen::Index k = 0; k < box.cols(); ++k) {
    const Eigen::Vector3d x = frame.WorldFromUtm({box(0, k), box(1, k), box_height(k)});
    frame.min_world = frame.min_world.cwiseMin(x);
    frame.max_world = frame.max_world.cwiseMax(x);
  }
  return frame;
}

}  // namespace eogs::camera
