// PNG line plots through gnuplot (Debian's gnuplot-nox, pngcairo terminal).
#pragma once

#include <string>
#include <vector>

namespace cdpr::cli {

struct PlotSeries {
  std::string title;
  std::vector<double> x, y;
  bool dashed = false;
};

struct PlotSpec {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
};

// Writes `png`; on failure (no gnuplot, gnuplot error) returns false with `error` set.
bool write_png_plot(const std::string& png, const PlotSpec& spec, std::string& error);

}  // namespace cdpr::cli
