// DSM registration of the DFC2019/EOGS protocol (METHOD.md §7.3): integer-pixel horizontal
// shift maximising the NaN-aware normalised cross-correlation (multiscale), then the mean
// vertical offset. All images are single-band [1, H, W] heights in metres, NaN = no data.
//
// Shift convention: a shift (dx, dy) means the prediction's content lies dx columns to the right
// and dy rows down of the truth's; the registered prediction is
//   registered(row, col) = prediction(row + dy, col + dx) + vertical_offset_m
// (NaN outside the prediction). In a north-up grid, east_m = dx * gsd and north_m = -dy * gsd.
#pragma once

#include "util/image.h"

namespace eogs::eval {

struct PixelShift {
  int dx = 0;  // columns (positive: the prediction's content is to the right of the truth's)
  int dy = 0;  // rows (positive: the prediction's content is below the truth's)
};

struct ShiftSearchOptions {
  int search_radius_px = 5;       // ± pixels searched at every pyramid level, >= 1
  int min_pyramid_size_px = 100;  // keep halving while min(H, W) > this, >= 8
  int max_shift_px = -1;          // bound on |dx| and |dy| at full resolution; -1 = none (the
                                  // pyramid reaches ±5·(2^(levels+1) − 1), ±75 px for 512 px)
  void Check() const;             // throws ConfigError naming the field
};

struct ShiftSearchResult {
  PixelShift shift;
  double ncc = 0.0;  // correlation at the chosen shift (NaN when it was undefined everywhere)
  int levels = 0;    // pyramid levels below full resolution
};

// NaN-aware 2×2 mean: out(r, c) = mean of the finite values among in(2r..2r+1, 2c..2c+1),
// NaN when none; size ceil(H/2) × ceil(W/2).
util::ImageF Downsample2xNanMean(const util::ImageF& image);

// Pearson correlation between truth(r, c) and prediction(r + dy, c + dx) over the pixels finite
// in both; NaN when fewer than 2 such pixels or either side has zero variance.
double NanAwareNcc(const util::ImageF& truth, const util::ImageF& prediction, PixelShift shift);

// Multiscale exhaustive search of the shift maximising NanAwareNcc: recurse on 2× downsampled
// images while min(H, W) > min_pyramid_size_px, then search ±search_radius_px around the doubled
// coarse estimate (0 at the coarsest level). Undefined correlations never win; when all
// are undefined (e.g. a flat prediction) the estimate of the coarser level (0 at the top) stays.
ShiftSearchResult FindShiftNcc(const util::ImageF& truth,
                               const util::ImageF& prediction,
                               const ShiftSearchOptions& options);

// prediction(r + dy, c + dx), NaN outside.
util::ImageF ApplyShift(const util::ImageF& prediction, PixelShift shift);

// mean(truth) − mean(prediction) over the pixels finite in both; NaN when there are none.
double MeanVerticalOffset(const util::ImageF& truth, const util::ImageF& prediction);

}  // namespace eogs::eval
