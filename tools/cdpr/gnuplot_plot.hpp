// PNG line plots through gnuplot (Debian's gnuplot-nox, pngcairo terminal).
#pragma once

#include <string>
#include <vector>

namespace cdpr::cli {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;
  bool points = false;  // markers instead of a line
};

struct PlotSpec {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  bool log_y = false;
};

// Writes `png`; on failure (no gnuplot, gnuplot error) returns false with `error` set.
bool write_png_plot(const std::string& png, const PlotSpec& spec, std::string& error);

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
bool write_png_map(const std::string& png, const MapSpec& spec, std::string& error);

}  // namespace cdpr::cli
