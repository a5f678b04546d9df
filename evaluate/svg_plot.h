// Small, dependency-free SVG figures for reports: line plots (learning curves) and top-down maps
// (obstacle outlines, trajectories, crash points). Output is well-formed XML.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace dcuprl {

struct PlotSeries {
  std::string label, color;
  std::vector<double> x, y;
  bool dashed = false, markers = false;
};

std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<PlotSeries>& series);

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
