// PNG plots through gnuplot (Debian's gnuplot-nox, pngcairo terminal): the cdpr tools' and the
// calibration's report. Host code: it runs a program; never in the cycle.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "cdpr/host/error.hpp"

namespace cdpr::host {

struct PlotSeries {
  PlotSeries() = default;
  PlotSeries(std::string title_, std::vector<double> x_, std::vector<double> y_, bool dashed_ = false)
      : title(std::move(title_)), x(std::move(x_)), y(std::move(y_)), dashed(dashed_) {}
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;
  bool points = false;  // markers instead of a line
  std::string color;    // a gnuplot colour spec ("rgb '#1b9e77'", "1"); empty: the next default
};

// A vertical dotted line across a panel (an arrival time), optionally labelled.
struct VerticalMark {
  double x = 0.0;
  std::string label;
  std::string color = "rgb 'gray30'";
};

struct PlotSpec {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  bool log_y = false;
  std::vector<VerticalMark> marks;
};

// Writes `png` whole (or not at all): kUnavailable without gnuplot, kIoError when it fails.
Error write_png_plot(const std::string& png, const PlotSpec& spec);

// Panels stacked vertically under one title (each PlotSpec's title heads its panel).
Error write_png_panels(const std::string& png, const std::string& title, const std::vector<PlotSpec>& panels);

// Maps side by side: points inside a region coloured by a value, points outside in grey.
struct MapPoint {
  double a, b, value;
};
struct MapPanel {
  std::string title;
  std::vector<MapPoint> inside, outside;
};
struct MapSpec {
  std::string title, x_label, y_label;
  std::vector<MapPanel> panels;
};
Error write_png_map(const std::string& png, const MapSpec& spec);

}  // namespace cdpr::host
