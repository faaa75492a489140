#include "cdpr/host/identification/experiment_rows.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace cdpr::host {
namespace {

using json = nlohmann::json;

bool numbers(const json& j, std::vector<double>& out) {
  if (!j.is_array()) return false;
  out.clear();
  for (const json& v : j) {
    if (!v.is_number()) return false;
    out.push_back(v.get<double>());
    if (!std::isfinite(out.back())) return false;
  }
  return true;
}

}  // namespace

bool parse_experiments(const std::string& text, const Robot& robot, std::vector<ExperimentRow>& out,
                       std::string& error) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    error = fmt::format("not JSON: {}", e.what());
    return false;
  }
  if (!doc.is_object() || !doc.contains("rows") || !doc["rows"].is_array()) {
    error = "the file needs an object with a \"rows\" array";
    return false;
  }
  std::string have;
  for (int i = 0; i < robot.n; ++i) have += std::string(i ? ", " : "") + robot.cables[i].name;
  std::vector<ExperimentRow> rows;
  int k = 0;
  for (const json& r : doc["rows"]) {
    ++k;
    ExperimentRow row;
    row.row = k;
    row.exp = r.contains("exp") && r["exp"].is_number_integer() ? r["exp"].get<int>() : k;
    const std::string where = fmt::format("row {} (exp {})", k, row.exp);
    if (!r.is_object() || !r.contains("cables") || !r["cables"].is_array() || !r.contains("l") ||
        !r.contains("f_exp")) {
      error = where + ": needs \"cables\", \"l\" and \"f_exp\"";
      return false;
    }
    const json& cj = r["cables"];
    if (cj.size() < 2 || cj.size() > static_cast<std::size_t>(robot.n)) {
      error = fmt::format("{}: {} cables; the robot file has {} ({})", where, cj.size(), robot.n, have);
      return false;
    }
    row.n_cables = static_cast<int>(cj.size());
    for (int c = 0; c < row.n_cables; ++c) {
      const std::string name = cj[c].is_string()           ? cj[c].get<std::string>()
                               : cj[c].is_number_integer() ? std::to_string(cj[c].get<int>())
                                                           : std::string("?");
      int idx = -1;
      for (int i = 0; i < robot.n; ++i)
        if (name == robot.cables[i].name) idx = i;
      if (idx < 0) {
        error = fmt::format("{}: cable '{}' is not in the robot file (it has {})", where, name, have);
        return false;
      }
      for (int m = 0; m < c; ++m)
        if (row.cables[m] == idx) {
          error = fmt::format("{}: cable '{}' is listed twice", where, name);
          return false;
        }
      row.cables[c] = idx;
    }
    std::vector<double> l, f, fm;
    if (!numbers(r["l"], l)) {
      error = where + ": \"l\" must be an array of finite numbers (m)";
      return false;
    }
    if (static_cast<int>(l.size()) != row.n_cables) {
      error = fmt::format("{}: {} lengths for {} cables", where, l.size(), row.n_cables);
      return false;
    }
    row.lengths.resize(row.n_cables);
    for (int c = 0; c < row.n_cables; ++c) {
      if (!(l[c] > 0.0)) {
        error = fmt::format("{}: length {} is {} (must be positive)", where, c + 1, l[c]);
        return false;
      }
      row.lengths[c] = l[c];
    }
    if (!numbers(r["f_exp"], f)) {
      error = where + ": \"f_exp\" must be an array of finite numbers (Hz; 0 = not identified)";
      return false;
    }
    const int lambda = 6 - row.n_cables;
    if (static_cast<int>(f.size()) > lambda) {
      error = fmt::format("{}: {} frequencies, but {} cables leave {} free coordinates", where, f.size(), row.n_cables,
                          lambda);
      return false;
    }
    bool have_ref = r.contains("f_model");
    if (have_ref && (!numbers(r["f_model"], fm) || fm.size() != f.size())) {
      error = where + ": \"f_model\" must hold one finite number per \"f_exp\"";
      return false;
    }
    // The rank of each entry's model mode among the ascending model frequencies.
    std::vector<int> order(f.size());
    std::iota(order.begin(), order.end(), 0);
    if (have_ref)
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fm[a] < fm[b]; });
    else
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
    std::vector<int> rank(f.size());
    for (std::size_t q = 0; q < order.size(); ++q) rank[order[q]] = static_cast<int>(q);
    for (std::size_t q = 0; q < f.size(); ++q) {
      if (f[q] < 0.0) {
        error = fmt::format("{}: f_exp[{}] = {} is negative", where, q + 1, f[q]);
        return false;
      }
      if (f[q] > 0.0) {
        row.f_exp.push_back(f[q]);
        row.mode.push_back(rank[q]);
      }
    }
    if (row.f_exp.empty()) {
      error = where + ": no identified frequency (every f_exp is 0)";
      return false;
    }
    // Ascending by mode rank.
    std::vector<int> by(row.f_exp.size());
    std::iota(by.begin(), by.end(), 0);
    std::sort(by.begin(), by.end(), [&](int a, int b) { return row.mode[a] < row.mode[b]; });
    std::vector<double> fs;
    std::vector<int> ms;
    for (int q : by) {
      fs.push_back(row.f_exp[q]);
      ms.push_back(row.mode[q]);
    }
    row.f_exp = fs;
    row.mode = ms;
    if (r.contains("pose")) {
      std::vector<double> p;
      if (!numbers(r["pose"], p) || p.size() != 6) {
        error = where + ": \"pose\" must hold 6 finite numbers";
        return false;
      }
      for (int q = 0; q < 6; ++q) row.pose[q] = p[q];
      row.has_guess = true;
      row.has_pose = r.contains("pose_measured") && r["pose_measured"].is_boolean() && r["pose_measured"].get<bool>();
    }
    if (r.contains("tensions")) {
      std::vector<double> t;
      if (!numbers(r["tensions"], t) || static_cast<int>(t.size()) != row.n_cables) {
        error = fmt::format("{}: \"tensions\" must hold {} finite numbers (N)", where, row.n_cables);
        return false;
      }
      row.tensions.resize(row.n_cables);
      for (int c = 0; c < row.n_cables; ++c) row.tensions[c] = t[c];
      row.has_tensions = true;
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) {
    error = "no rows";
    return false;
  }
  out = std::move(rows);
  return true;
}

bool read_experiments(const std::string& path, const Robot& robot, std::vector<ExperimentRow>& rows,
                      std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open";
    return false;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  if (!parse_experiments(ss.str(), robot, rows, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

}  // namespace cdpr::host
