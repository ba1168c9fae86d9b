#include "asperity/io/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "asperity/core/errors.h"
#include "asperity/core/stats.h"

namespace asperity {

std::vector<Rgb> colorize(std::span<const double> values, const ColorOptions& o) {
  if (!(o.low_percentile >= 0 && o.low_percentile < o.high_percentile && o.high_percentile <= 100))
    throw InvalidInput("colorize: need 0 <= low_percentile < high_percentile <= 100");
  // Nine samples of matplotlib's viridis at t = 0, 1/8, ..., 1, linearly interpolated.
  static constexpr std::array<std::array<double, 3>, 9> kViridis = {{{68, 1, 84},
                                                                     {71, 44, 122},
                                                                     {59, 81, 139},
                                                                     {44, 113, 142},
                                                                     {33, 144, 141},
                                                                     {39, 173, 129},
                                                                     {92, 200, 99},
                                                                     {170, 220, 50},
                                                                     {253, 231, 37}}};
  const double lo = percentile(values, o.low_percentile);
  const double hi = percentile(values, o.high_percentile);
  std::vector<Rgb> out(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    const double t = hi > lo ? std::clamp((values[i] - lo) / (hi - lo), 0.0, 1.0) : 0.0;
    const double x = t * 8;
    const auto k = std::min<size_t>(static_cast<size_t>(x), 7);
    const double f = x - static_cast<double>(k);
    for (int c = 0; c < 3; ++c)
      out[i][c] = static_cast<uint8_t>(
          std::lround(kViridis[k][c] + f * (kViridis[k + 1][c] - kViridis[k][c])));
  }
  return out;
}

}  // namespace asperity
