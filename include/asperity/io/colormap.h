#pragma once
/// \file colormap.h
/// \brief Per-vertex colours for viewing a scalar field in any mesh viewer.

#include <span>
#include <vector>

#include "asperity/io/mesh_io.h"

namespace asperity {

struct ColorOptions {
  /// Values at or below this percentile get the first colour. Default 1; range [0, 100).
  double low_percentile = 1.0;
  /// Values at or above this percentile get the last colour, so a few outliers cannot wash
  /// out the map. Default 99; range (low_percentile, 100].
  double high_percentile = 99.0;
};

/// Viridis (perceptually uniform, colour-blind safe) over [low, high] percentiles.
/// A constant field maps to the first colour.
std::vector<Rgb> colorize(std::span<const double> values, const ColorOptions& options = {});

}  // namespace asperity
