#include "gnuplot_plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <fmt/format.h>

namespace cdpr::cli {
namespace {
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}
}  // namespace

bool write_png_plot(const std::string& png, const PlotSpec& spec, std::string& error) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    error = "gnuplot is not installed (apt-get install gnuplot-nox)";
    return false;
  }
  std::string script = "set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'\n";
  script += "set output " + quoted(png) + "\n";
  script += "set title " + quoted(spec.title) + "\n";
  script += "set xlabel " + quoted(spec.x_label) + "\nset ylabel " + quoted(spec.y_label) + "\n";
  script += "set grid\nset key outside right\n";
  for (size_t k = 0; k < spec.series.size(); ++k) {
    script += fmt::format("$d{} << EOD\n", k);
    const PlotSeries& s = spec.series[k];
    for (size_t i = 0; i < s.x.size(); ++i) script += fmt::format("{:.9g} {:.9g}\n", s.x[i], s.y[i]);
    script += "EOD\n";
  }
  script += "plot ";
  for (size_t k = 0; k < spec.series.size(); ++k) {
    const PlotSeries& s = spec.series[k];
    script += fmt::format("$d{} with lines lw {} {} title {}{}", k, s.dashed ? 1 : 2, s.dashed ? "dt 2 lc rgb 'gray40'" : "",
                          quoted(s.title), k + 1 < spec.series.size() ? ", " : "\n");
  }
  const std::string script_path = png + ".gp";
  {
    std::ofstream f(script_path);
    f << script;
    if (!f) {
      error = "cannot write " + script_path;
      return false;
    }
  }
  const int rc = std::system(("gnuplot " + quoted(script_path) + " 2>&1").c_str());
  std::remove(script_path.c_str());
  if (rc != 0) {
    error = fmt::format("gnuplot failed writing {} (exit {})", png, rc);
    return false;
  }
  return true;
}

}  // namespace cdpr::cli
