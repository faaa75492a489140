#include "cdpr/host/io/gnuplot_plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "cdpr/host/io/atomic_file.hpp"

namespace cdpr::host {
namespace {
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

// A whole PNG: its signature first, its IEND chunk last (a full disk or a killed gnuplot leaves less).
bool whole_png(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return bytes.size() >= 20 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 &&
         bytes.compare(bytes.size() - 8, 4, "IEND") == 0;
}

// Runs a gnuplot script (its first line the terminal) that renders to a temporary name beside the
// PNG, checks the PNG is whole, then renames it over `png` (host/io: never a torn or stale plot).
Error run_gnuplot(const std::string& png, std::string script) {
  const std::string tmp = host::temporary_sibling(png) + ".png";
  const std::size_t eol = script.find('\n') + 1;
  script.insert(eol, "set output " + quoted(tmp) + "\n");
  script += "unset output\n";
  const std::string script_path = host::temporary_sibling(png) + ".gp";
  if (Error e = host::write_file_atomic(script_path, script)) return e;
  const int rc = std::system(("gnuplot " + quoted(script_path) + " 2>&1").c_str());
  std::remove(script_path.c_str());
  if (rc != 0 || !whole_png(tmp)) {
    std::remove(tmp.c_str());
    return make_error(Status::kIoError, rc != 0 ? fmt::format("gnuplot failed writing {} (exit {})", png, rc)
                                                : png + ": gnuplot wrote no whole PNG (a full disk?)");
  }
  return host::commit_file(tmp, png);
}

Error have_gnuplot() {
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) return Error::ok();
  return make_error(Status::kUnavailable, "gnuplot is not installed (apt-get install gnuplot-nox)");
}
}  // namespace

Error write_png_map(const std::string& png, const MapSpec& spec) {
  if (Error e = have_gnuplot()) return e;
  const size_t n = spec.panels.size();
  std::string script = fmt::format("set terminal pngcairo size {},560 enhanced font 'DejaVu Sans,10'\n", 80 + 480 * n);
  script += "set palette defined (0 '#b2182b', 0.5 '#fddbc7', 1 '#2166ac')\nset size ratio -1\nset grid\n";
  script += "set cblabel 'lowest tension [N]'\nset key below\n";
  script += fmt::format("set multiplot layout 1,{} title {}\n", n, quoted(spec.title));
  for (size_t k = 0; k < n; ++k) {
    const MapPanel& p = spec.panels[k];
    script += fmt::format("$in{} << EOD\n", k);
    for (const MapPoint& m : p.inside) script += fmt::format("{:.9g} {:.9g} {:.9g}\n", m.a, m.b, m.value);
    script += fmt::format("EOD\n$out{} << EOD\n", k);
    for (const MapPoint& m : p.outside) script += fmt::format("{:.9g} {:.9g}\n", m.a, m.b);
    script += "EOD\n";
    script += "set title " + quoted(p.title) + "\nset xlabel " + quoted(spec.x_label) + "\nset ylabel " +
              quoted(spec.y_label) + "\n";
    // gnuplot refuses to plot an empty data block: plot what there is.
    std::string plot;
    if (!p.inside.empty()) plot += fmt::format("$in{} using 1:2:3 with points pt 5 ps 1.2 palette title 'feasible'", k);
    if (!p.outside.empty())
      plot += fmt::format("{}$out{} using 1:2 with points pt 1 ps 0.6 lc rgb 'gray60' title 'not feasible'",
                          plot.empty() ? "" : ", ", k);
    if (plot.empty()) plot = "NaN notitle";
    script += "plot " + plot + "\n";
  }
  script += "unset multiplot\n";
  return run_gnuplot(png, script);
}

namespace {
// One panel's data blocks and plot command (blocks named by `tag`).
std::string panel_script(const PlotSpec& spec, const std::string& tag) {
  std::string script = "set title " + quoted(spec.title) + "\n";
  script += "set xlabel " + quoted(spec.x_label) + "\nset ylabel " + quoted(spec.y_label) + "\n";
  script += spec.log_y ? "set logscale y\n" : "unset logscale y\n";
  script += "unset arrow\nunset label\n";
  for (size_t k = 0; k < spec.marks.size(); ++k) {
    const VerticalMark& m = spec.marks[k];
    script += fmt::format("set arrow from {:.9g}, graph 0 to {:.9g}, graph 1 nohead dt 3 lc {}\n", m.x, m.x, m.color);
    if (!m.label.empty())
      script += fmt::format("set label {} at {:.9g}, graph 0.95 offset 0.3,0 font ',8' tc {}\n", quoted(m.label), m.x,
                            m.color);
  }
  for (size_t k = 0; k < spec.series.size(); ++k) {
    script += fmt::format("${}{} << EOD\n", tag, k);
    const PlotSeries& s = spec.series[k];
    for (size_t i = 0; i < s.x.size(); ++i) script += fmt::format("{:.9g} {:.9g}\n", s.x[i], s.y[i]);
    script += "EOD\n";
  }
  script += "plot ";
  for (size_t k = 0; k < spec.series.size(); ++k) {
    const PlotSeries& s = spec.series[k];
    const std::string color = s.color.empty() ? "" : " lc " + s.color;
    if (s.points)
      script += fmt::format("${}{} with points pt 7 ps 0.6 lc {} title {}", tag, k,
                            s.color.empty() ? "rgb 'gray50'" : s.color, quoted(s.title));
    else
      script += fmt::format("${}{} with lines lw {} {}{} title {}", tag, k, s.dashed ? 1 : 2, s.dashed ? "dt 2" : "",
                            s.color.empty() && s.dashed ? " lc rgb 'gray40'" : color, quoted(s.title));
    script += k + 1 < spec.series.size() ? ", " : "\n";
  }
  return script;
}
}  // namespace

Error write_png_plot(const std::string& png, const PlotSpec& spec) {
  if (Error e = have_gnuplot()) return e;
  std::string script = "set terminal pngcairo size 1000,600 enhanced font 'DejaVu Sans,11'\n";
  script += "set grid\nset key outside right\n";
  script += panel_script(spec, "d");
  return run_gnuplot(png, script);
}

Error write_png_panels(const std::string& png, const std::string& title, const std::vector<PlotSpec>& panels) {
  if (Error e = have_gnuplot()) return e;
  std::string script =
      fmt::format("set terminal pngcairo size 1100,{} enhanced font 'DejaVu Sans,10'\n", 60 + 260 * panels.size());
  script += "set grid\nset key outside right\n";
  script += fmt::format("set multiplot layout {},1 title {}\n", panels.size(), quoted(title));
  for (size_t k = 0; k < panels.size(); ++k) script += panel_script(panels[k], fmt::format("p{}_", k));
  script += "unset multiplot\n";
  return run_gnuplot(png, script);
}

}  // namespace cdpr::host
