#pragma once
// Segment / sphere intersection shared by the window builder (its edge points, window.cpp)
// and the robust smoothing step (the crossing points of its curve, smoothing.cpp).

#include <algorithm>
#include <cmath>
#include <limits>

namespace asperity::detail {

/// For a point f inside the sphere of squared radius r2 centred at the origin (|f|^2 < r2)
/// and a direction d, the parameter t > 0 at which f + t d leaves the sphere, clamped to
/// (0, 1]. Uses the cancellation-free form of the positive root.
inline double sphere_exit(double fx, double fy, double fz, double dx, double dy, double dz,
                          double r2) {
  const double dd = dx * dx + dy * dy + dz * dz;
  const double q = fx * dx + fy * dy + fz * dz;
  const double c = fx * fx + fy * fy + fz * fz - r2;  // < 0
  if (!(dd > 0)) return 1.0;
  const double s = std::sqrt(std::max(0.0, q * q - dd * c));
  const double t = q >= 0 ? -c / (q + s) : (s - q) / dd;
  return std::clamp(t, std::numeric_limits<double>::min(), 1.0);
}

}  // namespace asperity::detail
