// The scene frame of METHOD §1.2: normalised UTM. World coordinates are
// x = (E - E0, N - N0, h) / s, with (E0, N0, 0) the centre and s the scale in metres (one scale
// for all three axes, so angles are preserved). h is the WGS 84 ellipsoidal height in metres.
// UTM is treated as a locally Euclidean frame: meridian convergence and the 0.9996 scale factor
// are ignored, as in the reference.
#pragma once

#include "camera/local_frame.h"
#include "camera/rpc_model.h"

#include <Eigen/Core>

#include <vector>

namespace eogs::camera {

// One view's RPC and the size (pixels) of the raster the RPC is defined for.
struct RpcView {
  RpcModel rpc;
  int width = 0;
  int height = 0;
};

struct SceneFrame {
  UtmZone zone;                                          // UTM zone of every UTM coordinate below
  Eigen::Vector3d center_utm = Eigen::Vector3d::Zero();  // c = (E0, N0, 0), metres
  double scale_m = 1.0;                                  // s, metres
  Eigen::Vector3d min_world = -Eigen::Vector3d::Ones();  // per-axis bounds of the box vertices
  Eigen::Vector3d max_world = Eigen::Vector3d::Ones();
  double min_height_m = 0.0;  // height range the frame was built for (ellipsoidal, metres)
  double max_height_m = 0.0;

  // (easting_m, northing_m, h_m) -> world x.
  Eigen::Vector3d WorldFromUtm(const Eigen::Vector3d& utm_enh) const {
    return (utm_enh - center_utm) / scale_m;
  }
  // world x -> (easting_m, northing_m, h_m).
  Eigen::Vector3d UtmFromWorld(const Eigen::Vector3d& x_world) const {
    return x_world * scale_m + center_utm;
  }
};

// Builds the frame from every view (METHOD §1.2): the 4 image corners (col in {0, W-1}, row in
// {0, H-1}) of each view localised at h = min_height_m and h = max_height_m (the "box" vertices)
// and at h = 0 (the "ground" vertices), converted to UTM; c = mean of the ground vertices (its
// height is exactly 0), s = max distance from c to a box vertex, min_world/max_world = per-axis
// bounds of the box vertices in world coordinates.
//
// Zone: the reference keeps the zone of the LAST UTM conversion; here it is the zone of the mean
// longitude/latitude of the ground vertices (the scene centre), and every vertex is converted in
// that one zone. For a scene inside one zone, as JAX_068 (17N), the two are identical; for a scene
// straddling a zone border this one stays well defined.
//
// Throws ConfigError for an empty or non-finite height range (min_height_m >= max_height_m),
// InputError when `views` is empty or a size is not positive, NumericError when a corner cannot be
// localised.
SceneFrame BuildSceneFrame(const std::vector<RpcView>& views,
                           double min_height_m,
                           double max_height_m);

}  // namespace eogs::camera
