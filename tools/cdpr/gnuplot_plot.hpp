// The tools' PNG plots: host/io/gnuplot_plot.hpp (one implementation, shared with the calibration's report).
#pragma once

#include "cdpr/host/io/gnuplot_plot.hpp"

namespace cdpr::cli {

using host::MapPanel;
using host::MapPoint;
using host::MapSpec;
using host::PlotSeries;
using host::PlotSpec;
using host::VerticalMark;
using host::write_png_map;
using host::write_png_panels;
using host::write_png_plot;

}  // namespace cdpr::cli
