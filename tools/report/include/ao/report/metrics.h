// Error metrics of an AO image against a reference (issue 5 item 1): MAE, RMSE, bias, max error,
// percentiles, PSNR, SSIM (Wang et al. 2004) and the noise-aware MSE, over a pixel mask.
// All metrics are on accessibility A in [0,1], linear (DESIGN.md §1). docs/report.md defines them.
#pragma once

#include <cstdint>
#include <vector>

#include "ao/core/image.h"

namespace ao::report {

// 1 = pixel belongs to the set, 0 = not. Same size as the images it masks.
using Mask = Image2D<std::uint8_t>;

// PSNR of identical images (MSE = 0) is reported as this many dB instead of +inf, so JSON never
// holds inf/NaN. Any MSE a float image can produce gives far less (MSE >= 1e-45 -> <= 450 dB).
inline constexpr double kPsnrCapDb = 999.0;

// SSIM constants, Wang, Bovik, Sheikh, Simoncelli, "Image quality assessment: from error
// visibility to structural similarity", IEEE TIP 13(4), 2004, section III.C and eq. 13.
struct SsimSettings {
  int windowRadius = 5;       // default 5: an 11x11 window (Wang et al. 2004); range [1, 64] px
  double sigma = 1.5;         // default 1.5 px: std dev of the circular-symmetric Gaussian weights; > 0
  double k1 = 0.01;           // default 0.01 (Wang et al.): C1 = (K1 L)^2
  double k2 = 0.03;           // default 0.03 (Wang et al.): C2 = (K2 L)^2
  double dynamicRange = 1.0;  // L, default 1: accessibility spans [0,1]
};

// Local SSIM per window centre. Borders: only 'valid' windows (every tap inside the image), as
// the reference MATLAB ssim_index (filter2 'valid'); a centre (x,y) has a window iff
// r <= x < width-r and r <= y < height-r. Computed in double; deterministic for any thread count.
struct SsimMap {
  int radius = 5;
  Image2D<double> value;  // full image size; entries without a window are 0 and unused
  bool HasWindow(int x, int y) const {
    return x >= radius && y >= radius && x < value.width - radius && y < value.height - radius;
  }
};
SsimMap ComputeSsimMap(const Plane& test, const Plane& reference, const SsimSettings& settings = {});

// Per-pixel inputs. Planes are borrowed (not owned) and must outlive the call; equal sizes.
struct MetricInputs {
  const Plane* test = nullptr;               // required: accessibility under test
  const Plane* reference = nullptr;          // required: reference accessibility
  const Plane* referenceStdError = nullptr;  // optional: reference standard error of the mean
  const Plane* testStdError = nullptr;       // optional: when the test is itself a Monte Carlo estimate
};

// Statistics of e = test - reference over one pixel set. When pixels == 0 all other fields are 0.
struct ErrorStats {
  std::int64_t pixels = 0;
  double mae = 0;     // mean |e|
  double mse = 0;     // mean e^2
  double rmse = 0;    // sqrt(mse)
  double bias = 0;    // mean e (signed: > 0 means the test is too open/bright)
  double maxAbs = 0;  // max |e|, at (maxX, maxY): the first such pixel in raster order
  int maxX = -1;
  int maxY = -1;
  double p95Abs = 0;  // nearest-rank percentiles of |e|: the ceil(p/100 * n)-th smallest value
  double p99Abs = 0;
  double psnrDb = 0;             // 10 log10(1 / mse), peak 1; kPsnrCapDb when mse == 0
  bool hasSsim = false;          // false when no valid 11x11 window is centred in the set
  double ssim = 0;               // mean local SSIM over window centres in the set
  std::int64_t ssimWindows = 0;  // number of those centres
  bool hasNoise = false;         // true when a standard-error plane was given
  double noiseAwareMse = 0;      // mean(e^2 - sigma^2): unbiased estimate of the MSE to the truth
  double noiseAwareMseSe = 0;    // standard error of that mean
  double referenceNoiseRms = 0;  // sqrt(mean sigma^2): RMSE a perfect test would show (noise floor)
  double biasSe = 0;             // sqrt(sum sigma^2) / n: standard error of `bias` from the noise
};

// Statistics over the pixels with mask != 0. `ssim` may be null (no SSIM fields then).
ErrorStats ComputeStats(const MetricInputs& inputs, const Mask& mask, const SsimMap* ssim);

// Nearest-rank percentile of `values` (p in (0,100]): the ceil(p/100 n)-th smallest; 0 if empty.
// Reorders `values`.
double NearestRankPercentile(std::vector<double>& values, double p);

}  // namespace ao::report
