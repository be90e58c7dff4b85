// Differentiable bilinear sampling of a planar image at arbitrary normalised coordinates, with
// the pixel-centre convention of camera/pixel_convention.h (pixel i at (2i+1)/size − 1; ±1 are the
// outer pixel edges). Used by shadow mapping (METHOD §3.5), the view-consistency terms (§4.2)
// and the flow warp (§6.4). Gradients go to the image values and to the coordinates.
#pragma once

#include "util/image.h"

#include <optional>

namespace eogs::splat {

enum class SamplerPadding {
  kZeros,   // taps outside the raster read 0
  kBorder,  // the pixel coordinate is clamped to the raster (no coordinate gradient there)
};

struct SamplerOptions {
  SamplerPadding padding = SamplerPadding::kZeros;
  // When set, a sample whose |u| > 1 or |v| > 1 (outside the raster's outer edges), or whose
  // coordinate is not finite, is this value in every channel and gets no gradient
  // (METHOD §3.5 uses −100 for out-of-frame altitudes).
  std::optional<float> out_of_range_value;
};

// image [C, H, W]; uv [2, Hq, Wq] with plane 0 = u (column) and plane 1 = v (row), normalised
// to the image's raster. Returns [C, Hq, Wq]. Non-finite coordinates sample 0 unless
// out_of_range_value is set.
util::ImageF SampleBilinear(const util::ImageF& image,
                            const util::ImageF& uv,
                            const SamplerOptions& options);

// Backward of SampleBilinear: given dL/dout [C, Hq, Wq], adds dL/dimage into *dL_dimage (shaped
// like image; null to skip) and dL/duv into *dL_duv (shaped like uv; null to skip).
// Deterministic (fixed summation order).
void SampleBilinearBackward(const util::ImageF& image,
                            const util::ImageF& uv,
                            const SamplerOptions& options,
                            const util::ImageF& dL_dout,
                            util::ImageF* dL_dimage,
                            util::ImageF* dL_duv);

}  // namespace eogs::splat
