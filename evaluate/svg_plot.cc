#include "evaluate/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace dcuprl {

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", v);
  return b;
}

std::string tick_label(double v) {
  char b[32];
  const double a = std::fabs(v);
  std::snprintf(b, sizeof(b), a >= 1000 ? "%.0f" : a >= 10 ? "%.0f" : a >= 1 ? "%.1f" : "%.2f", v);
  return b;
}

bool has_band(const PlotSeries& s, size_t i) {
  return i < s.lo.size() && i < s.hi.size() && std::isfinite(s.lo[i]) && std::isfinite(s.hi[i]);
}

// About five round ticks over [lo, hi].
std::vector<double> ticks(double lo, double hi) {
  const double span = hi - lo, raw = span / 5, mag = std::pow(10, std::floor(std::log10(raw)));
  const double step = raw / mag < 1.5 ? mag : raw / mag < 3.5 ? 2 * mag : raw / mag < 7.5 ? 5 * mag : 10 * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) t.push_back(std::fabs(v) < 1e-12 ? 0 : v);
  return t;
}

// The horizontal grid lines with their tick labels over [y0, y1], and the plot's frame.
template <class ToY>
void y_grid_and_frame(std::ostringstream& o, double y0, double y1, const ToY& Y, double L, double T, double pw, double ph) {
  for (double v : ticks(y0, y1)) {
    o << "<line x1=\"" << L << "\" y1=\"" << num(Y(v)) << "\" x2=\"" << L + pw << "\" y2=\"" << num(Y(v))
      << "\" stroke=\"#e5e5e5\"/><text x=\"" << L - 6 << "\" y=\"" << num(Y(v) + 4) << "\" text-anchor=\"end\">"
      << tick_label(v) << "</text>\n";
  }
  o << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#444\"/>\n";
}

}  // namespace

std::string line_plot_svg(const std::string& title, const std::string& x_label, const std::string& y_label,
                          const std::vector<PlotSeries>& series) {
  size_t longest = 0;
  for (const PlotSeries& s : series) longest = std::max(longest, s.label.size());
  // The legend's column is as wide as its longest label (about 7 px a character at 12 px).
  const double L = 64, R = std::max(170.0, 48 + 7.0 * static_cast<double>(longest)), T = 34, B = 48, pw = 406, W = L + pw + R,
               H = 360, ph = H - T - B;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
      if (has_band(s, i)) y0 = std::min(y0, s.lo[i]), y1 = std::max(y1, s.hi[i]);
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-12) x1 = x0 + 1;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad, y1 += pad;
  auto X = [&](double x) { return L + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return T + ph - (y - y0) / (y1 - y0) * ph; };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " "
    << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << L << "\" y=\"20\" font-size=\"14\">" << xml_escape(title) << "</text>\n";
  for (double v : ticks(x0, x1)) {
    o << "<line x1=\"" << num(X(v)) << "\" y1=\"" << T << "\" x2=\"" << num(X(v)) << "\" y2=\"" << T + ph
      << "\" stroke=\"#e5e5e5\"/><text x=\"" << num(X(v)) << "\" y=\"" << T + ph + 16 << "\" text-anchor=\"middle\">"
      << tick_label(v) << "</text>\n";
  }
  y_grid_and_frame(o, y0, y1, Y, L, T, pw, ph);
  o << "<text x=\"" << L + pw / 2 << "\" y=\"" << H - 10 << "\" text-anchor=\"middle\">" << xml_escape(x_label) << "</text>\n";
  o << "<text transform=\"translate(16," << T + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << xml_escape(y_label)
    << "</text>\n";
  for (const PlotSeries& s : series) {  // bands first, under every line
    std::string upper, lower;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !has_band(s, i)) continue;
      upper += num(X(s.x[i])) + "," + num(Y(s.hi[i])) + " ";
      lower = num(X(s.x[i])) + "," + num(Y(s.lo[i])) + " " + lower;
    }
    if (upper.empty()) continue;
    o << "<polygon fill=\"" << s.color << "\" fill-opacity=\"0.18\" stroke=\"none\" points=\"" << upper << lower << "\"/>\n";
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    std::string pts;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) pts += num(X(s.x[i])) + "," + num(Y(s.y[i])) + " ";
    }
    o << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"1.6\"" << (s.dashed ? " stroke-dasharray=\"5,3\"" : "")
      << " points=\"" << pts << "\"/>\n";
    if (s.markers) {
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        o << "<circle cx=\"" << num(X(s.x[i])) << "\" cy=\"" << num(Y(s.y[i])) << "\" r=\"3\" fill=\"" << s.color << "\"/>\n";
      }
    }
    const double ly = T + 12 + 18 * static_cast<double>(k);
    o << "<line x1=\"" << L + pw + 10 << "\" y1=\"" << ly << "\" x2=\"" << L + pw + 34 << "\" y2=\"" << ly << "\" stroke=\""
      << s.color << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"5,3\"" : "") << "/><text x=\"" << L + pw + 40
      << "\" y=\"" << ly + 4 << "\">" << xml_escape(s.label) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::string interval_plot_svg(const std::string& title, const std::string& y_label, const std::vector<IntervalCategory>& categories,
                              double y_lo, double y_hi) {
  size_t longest = 0;
  for (const IntervalCategory& c : categories) longest = std::max(longest, c.label.size());
  // Category labels run at 35 degrees below the axis: the bottom margin grows with the longest; the plot is
  // as wide as its title (at most about 8 px a character at 14 px).
  const double L = 64, T = 34, column = 90,
               pw = std::max({240.0, column * static_cast<double>(categories.size()), 8.0 * static_cast<double>(title.size())}),
               R = std::max(16.0, 5.8 * static_cast<double>(longest) - column / 2),
               B = 40 + 4.2 * static_cast<double>(longest), W = L + pw + R, ph = 260, H = T + ph + B;
  double y0 = y_lo, y1 = y_hi;
  if (!(y0 < y1)) {
    y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
    for (const IntervalCategory& c : categories) {
      for (double v : c.points) {
        if (std::isfinite(v)) y0 = std::min(y0, v), y1 = std::max(y1, v);
      }
      for (double v : {c.estimate, c.lo, c.hi}) {
        if (std::isfinite(v)) y0 = std::min(y0, v), y1 = std::max(y1, v);
      }
    }
    if (!std::isfinite(y0)) y0 = 0, y1 = 1;
    if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
    const double pad = 0.05 * (y1 - y0);
    y0 -= pad, y1 += pad;
  }
  auto Y = [&](double y) { return T + ph - (std::clamp(y, y0, y1) - y0) / (y1 - y0) * ph; };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " "
    << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << L << "\" y=\"20\" font-size=\"14\">" << xml_escape(title) << "</text>\n";
  y_grid_and_frame(o, y0, y1, Y, L, T, pw, ph);
  o << "<text transform=\"translate(16," << T + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << xml_escape(y_label)
    << "</text>\n";
  const double step = pw / static_cast<double>(std::max<size_t>(1, categories.size()));
  for (size_t k = 0; k < categories.size(); ++k) {
    const IntervalCategory& c = categories[k];
    const double cx = L + step * (static_cast<double>(k) + 0.5);
    // The interval as a light bar, the estimate as a dark tick across it, the points beside it.
    o << "<rect x=\"" << num(cx - 14) << "\" y=\"" << num(Y(c.hi)) << "\" width=\"28\" height=\"" << num(std::max(1.0, Y(c.lo) - Y(c.hi)))
      << "\" fill=\"" << c.color << "\" fill-opacity=\"0.3\" stroke=\"" << c.color << "\"/>\n";
    o << "<line x1=\"" << num(cx - 18) << "\" y1=\"" << num(Y(c.estimate)) << "\" x2=\"" << num(cx + 18) << "\" y2=\"" << num(Y(c.estimate))
      << "\" stroke=\"" << c.color << "\" stroke-width=\"3\"/>\n";
    for (size_t i = 0; i < c.points.size(); ++i) {
      if (!std::isfinite(c.points[i])) continue;
      const double dx = 24 + 6 * static_cast<double>(i % 4);  // spread sideways so equal values stay visible
      o << "<circle cx=\"" << num(cx + dx) << "\" cy=\"" << num(Y(c.points[i])) << "\" r=\"3.5\" fill=\"" << c.color
        << "\" fill-opacity=\"0.8\" stroke=\"#222\" stroke-width=\"0.5\"/>\n";
    }
    o << "<text transform=\"translate(" << num(cx) << "," << T + ph + 14 << ") rotate(35)\">" << xml_escape(c.label) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::string map_svg(const MapFigure& f) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto grow = [&](double x, double y) { x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y); };
  for (const auto& w : f.walls) grow(w[0], w[1]), grow(w[2], w[3]);
  for (const auto& p : f.paths)
    for (const auto& q : p.points) grow(q[0], q[1]);
  if (!std::isfinite(x0)) x0 = -1, x1 = 1, y0 = -1, y1 = 1;
  const double m = 0.3, span = std::max(x1 - x0, y1 - y0) + 2 * m, S = 440, scale = S / span;
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  auto X = [&](double x) { return 10 + (x - cx + span / 2) * scale; };
  auto Y = [&](double y) { return 40 + (cy + span / 2 - y) * scale; };  // +y up
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << S + 20 << "\" height=\"" << S + 74 << "\" viewBox=\"0 0 "
    << S + 20 << " " << S + 74 << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"10\" y=\"20\" font-size=\"14\">" << xml_escape(f.title) << "</text>\n";
  for (const auto& w : f.walls) {
    o << "<line x1=\"" << num(X(w[0])) << "\" y1=\"" << num(Y(w[1])) << "\" x2=\"" << num(X(w[2])) << "\" y2=\"" << num(Y(w[3]))
      << "\" stroke=\"#222\" stroke-width=\"1.5\"/>\n";
  }
  for (const auto& p : f.paths) {
    std::string pts;
    for (const auto& q : p.points) pts += num(X(q[0])) + "," + num(Y(q[1])) + " ";
    o << "<polyline fill=\"none\" stroke=\"" << p.color << "\" stroke-opacity=\"0.7\" stroke-width=\"1.2\" points=\"" << pts << "\"/>\n";
  }
  for (const auto& s : f.starts) o << "<circle cx=\"" << num(X(s[0])) << "\" cy=\"" << num(Y(s[1])) << "\" r=\"2\" fill=\"#1f77b4\"/>\n";
  for (const auto& c : f.crashes) {
    const double a = X(c[0]), b = Y(c[1]);
    o << "<path d=\"M" << num(a - 4) << "," << num(b - 4) << " L" << num(a + 4) << "," << num(b + 4) << " M" << num(a - 4) << ","
      << num(b + 4) << " L" << num(a + 4) << "," << num(b - 4) << "\" stroke=\"#d62728\" stroke-width=\"2\"/>\n";
  }
  o << "<text x=\"10\" y=\"" << S + 52 << "\">black: obstacles at flight altitude; green: success; orange: crashed</text>\n"
    << "<text x=\"10\" y=\"" << S + 66 << "\">red x: every crash point; blue dot: start; 1 m = " << num(scale) << " px</text>\n</svg>\n";
  return o.str();
}

}  // namespace dcuprl
