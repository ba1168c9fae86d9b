#pragma once
/// \file charts.h
/// \brief SVG charts of the experiment reports: a line chart (several (x, y) series on
/// common linear axes), step-line histograms on common bins, and grouped bar charts. All
/// share one palette (viridis samples, then three extras; colour-blind friendly) and one
/// small SVG writer.

#include <string>
#include <utility>
#include <vector>

namespace asperity::experiments {

/// One series of a line chart: points joined in the given order, or markers only.
struct PlotSeries {
  std::string label;
  std::vector<std::pair<double, double>> points;  ///< (x, y); non-finite points are skipped
  bool markers_only = false;
  std::string colour;  ///< empty: the palette colour of the series' index
};

/// Series on common linear axes with a 5 % margin around the data (non-negative data keeps
/// a non-negative axis), five ticks per axis, a marker on every point and a legend on the
/// right. 700 x 400 px.
std::string line_chart_svg(const std::string& title, const std::string& x_label,
                           const std::string& y_label, const std::vector<PlotSeries>& series);

/// Values of one quantity (one histogram each).
struct Series {
  std::string label;
  std::vector<double> values;
};

/// Histograms of each series on the same `bins` bins, as fractions of each series' values,
/// drawn as step lines so that several distributions compare on one plot. The range ends at
/// the largest 99.5th percentile so that a few outliers do not squash the profile; the last
/// bin collects everything above. 640 x 360 px.
std::string histogram_svg(const std::string& title, const std::vector<Series>& series,
                          int bins = 40);

/// Grouped bars: one group per entry of `groups`, one bar per entry of `names`;
/// values[group][name] >= 0.
std::string bar_chart_svg(const std::string& title, const std::vector<std::string>& groups,
                          const std::vector<std::string>& names,
                          const std::vector<std::vector<double>>& values);

}  // namespace asperity::experiments
