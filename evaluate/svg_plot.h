// Small, dependency-free SVG figures for reports: line plots (learning curves, optionally with a band),
// interval plots (a value per training seed and an estimate with its interval, per category) and top-down
// maps (obstacle outlines, trajectories, crash points). Output is well-formed XML.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace dcuprl {

struct PlotSeries {
  std::string label, color;
  std::vector<double> x, y;
  bool dashed = false, markers = false;
  std::vector<double> lo, hi;  // a band drawn under the line where given, one a point
};

std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<PlotSeries>& series);

// One category of an interval plot: a dot a point, and an estimate with its interval as a bar.
struct IntervalCategory {
  std::string label, color;
  std::vector<double> points;
  double estimate = 0, lo = 0, hi = 0;
};

// y_lo < y_hi fixes the y axis (a percentage's 0 to 100); otherwise it fits the data.
std::string interval_plot_svg(const std::string& title, const std::string& y_label, const std::vector<IntervalCategory>& categories,
                              double y_lo = 0, double y_hi = 0);

struct MapPath {
  std::vector<std::array<double, 2>> points;
  std::string color;
};

struct MapFigure {
  std::string title;
  std::vector<std::array<double, 4>> walls;  // obstacle outline segments x0 y0 x1 y1
  std::vector<MapPath> paths;
  std::vector<std::array<double, 2>> crashes, starts;
};

std::string map_svg(const MapFigure& figure);

std::string xml_escape(const std::string& text);

}  // namespace dcuprl
