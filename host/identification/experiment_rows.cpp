#include "cdpr/host/identification/experiment_rows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdpr/host/io/atomic_file.hpp"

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

Error bad(std::string message) {
  return make_error(Status::kInvalidArgument, std::move(message));
}

// The row's cables by name (or number) among the robot file's `have`.
Error row_cables(const json& r, const Robot& robot, const std::string& where, const std::string& have,
                 ExperimentRow& row) {
  const json& cj = r["cables"];
  if (cj.size() < 2 || cj.size() > static_cast<std::size_t>(robot.n))
    return bad(fmt::format("{}: {} cables; the robot file has {} ({})", where, cj.size(), robot.n, have));
  row.n_cables = static_cast<int>(cj.size());
  for (int c = 0; c < row.n_cables; ++c) {
    // A number keeps every digit (4294967297 is not cable 1: no cast to int before the lookup).
    const std::string name = cj[c].is_string()            ? cj[c].get<std::string>()
                             : cj[c].is_number_unsigned() ? std::to_string(cj[c].get<std::uint64_t>())
                             : cj[c].is_number_integer()  ? std::to_string(cj[c].get<std::int64_t>())
                                                          : cj[c].dump();
    int idx = -1;
    for (int i = 0; i < robot.n; ++i)
      if (name == robot.cables[i].name) idx = i;
    if (idx < 0) return bad(fmt::format("{}: cable '{}' is not in the robot file (it has {})", where, name, have));
    for (int m = 0; m < c; ++m)
      if (row.cables[m] == idx) return bad(fmt::format("{}: cable '{}' is listed twice", where, name));
    row.cables[c] = idx;
  }
  return Error::ok();
}

Error row_lengths(const json& r, const std::string& where, ExperimentRow& row) {
  std::vector<double> l;
  if (!numbers(r["l"], l)) return bad(where + ": \"l\" must be an array of finite numbers (m)");
  if (static_cast<int>(l.size()) != row.n_cables)
    return bad(fmt::format("{}: {} lengths for {} cables", where, l.size(), row.n_cables));
  row.lengths.resize(row.n_cables);
  for (int c = 0; c < row.n_cables; ++c) {
    if (!(l[c] > 0.0)) return bad(fmt::format("{}: length {} is {} (must be positive)", where, c + 1, l[c]));
    row.lengths[c] = l[c];
  }
  return Error::ok();
}

// The identified frequencies (f_exp > 0), each with the rank of its model mode among the ascending
// model frequencies (f_model's order, or f_exp's without one), sorted by that rank.
Error row_frequencies(const json& r, const std::string& where, ExperimentRow& row) {
  std::vector<double> f, fm;
  if (!numbers(r["f_exp"], f))
    return bad(where + ": \"f_exp\" must be an array of finite numbers (Hz; 0 = not identified)");
  const int lambda = 6 - row.n_cables;
  if (static_cast<int>(f.size()) > lambda)
    return bad(fmt::format("{}: {} frequencies, but {} cables leave {} free coordinates", where, f.size(), row.n_cables,
                           lambda));
  const bool have_ref = r.contains("f_model");
  if (have_ref && (!numbers(r["f_model"], fm) || fm.size() != f.size()))
    return bad(where + ": \"f_model\" must hold one finite number per \"f_exp\"");
  std::vector<int> order(f.size());
  std::iota(order.begin(), order.end(), 0);
  if (have_ref)
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fm[a] < fm[b]; });
  else
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
  std::vector<int> rank(f.size());
  for (std::size_t q = 0; q < order.size(); ++q) rank[order[q]] = static_cast<int>(q);
  for (std::size_t q = 0; q < f.size(); ++q) {
    if (f[q] < 0.0) return bad(fmt::format("{}: f_exp[{}] = {} is negative", where, q + 1, f[q]));
    if (f[q] > 0.0) {
      row.f_exp.push_back(f[q]);
      row.mode.push_back(rank[q]);
    }
  }
  if (row.f_exp.empty()) return bad(where + ": no identified frequency (every f_exp is 0)");
  std::vector<int> by(row.f_exp.size());  // ascending by mode rank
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
  return Error::ok();
}

// The optional measured (or guessed) pose and measured tensions.
Error row_measurements(const json& r, const std::string& where, ExperimentRow& row) {
  if (r.contains("pose")) {
    std::vector<double> p;
    if (!numbers(r["pose"], p) || p.size() != 6) return bad(where + ": \"pose\" must hold 6 finite numbers");
    for (int q = 0; q < 6; ++q) row.pose[q] = p[q];
    row.has_guess = true;
    row.has_pose = r.contains("pose_measured") && r["pose_measured"].is_boolean() && r["pose_measured"].get<bool>();
  }
  if (r.contains("tensions")) {
    std::vector<double> t;
    if (!numbers(r["tensions"], t) || static_cast<int>(t.size()) != row.n_cables)
      return bad(fmt::format("{}: \"tensions\" must hold {} finite numbers (N)", where, row.n_cables));
    row.tensions.resize(row.n_cables);
    for (int c = 0; c < row.n_cables; ++c) row.tensions[c] = t[c];
    row.has_tensions = true;
  }
  return Error::ok();
}

// `exp`: an integer in 0..kMaxExp, else the row number (a value out of range is refused, never wrapped).
constexpr std::int64_t kMaxExp = 1000000000;
Error row_exp(const json& r, int k, int& exp) {
  exp = k;
  if (!r.is_object() || !r.contains("exp")) return Error::ok();
  const json& e = r["exp"];
  if (!e.is_number_integer()) return bad(fmt::format("row {}: \"exp\" must be an integer, got {}", k, e.dump()));
  const bool in_range = e.is_number_unsigned() ? e.get<std::uint64_t>() <= static_cast<std::uint64_t>(kMaxExp)
                                               : e.get<std::int64_t>() >= 0 && e.get<std::int64_t>() <= kMaxExp;
  if (!in_range) return bad(fmt::format("row {}: \"exp\" = {} is outside 0..{}", k, e.dump(), kMaxExp));
  exp = static_cast<int>(e.get<std::int64_t>());
  return Error::ok();
}

Result<ExperimentRow> parse_row(const json& r, int k, const Robot& robot, const std::string& have) {
  ExperimentRow row;
  row.row = k;
  if (Error e = row_exp(r, k, row.exp)) return e;
  const std::string where = fmt::format("row {} (exp {})", k, row.exp);
  if (!r.is_object() || !r.contains("cables") || !r["cables"].is_array() || !r.contains("l") || !r.contains("f_exp"))
    return bad(where + ": needs \"cables\", \"l\" and \"f_exp\"");
  if (Error e = row_cables(r, robot, where, have, row)) return e;
  if (Error e = row_lengths(r, where, row)) return e;
  if (Error e = row_frequencies(r, where, row)) return e;
  if (Error e = row_measurements(r, where, row)) return e;
  return row;
}

}  // namespace

namespace {
struct TooManyRows {};  // thrown by the parser's callback: the cap, applied while parsing
}  // namespace

Result<std::vector<ExperimentRow>> parse_experiments(const std::string& text, const Robot& robot) {
  json doc;
  // The row being read when the parser fails: an element opened at depth 2 inside "rows" is one of
  // its rows (the callback sees each before the lexer reaches its numbers). The row cap is applied
  // here, while parsing: 2.7 million empty rows in 8 MB were parsed whole before the cap refused them.
  int reading_row = 0;
  bool in_rows = false;
  const json::parser_callback_t count_rows = [&](int depth, json::parse_event_t event, json& parsed) {
    using E = json::parse_event_t;
    if (depth == 1 && event == E::key) in_rows = parsed == "rows";
    if (in_rows && depth == 2 && (event == E::object_start || event == E::array_start || event == E::value) &&
        ++reading_row > static_cast<int>(kMaxExperimentRows))
      throw TooManyRows{};
    return true;
  };
  try {
    doc = json::parse(text, count_rows);
  } catch (const TooManyRows&) {
    return bad(fmt::format("more than {} rows: at most {} are read (refused while parsing)", kMaxExperimentRows,
                           kMaxExperimentRows));
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    const std::string at = reading_row > 0 ? fmt::format("row {}: ", reading_row) : std::string();
    return bad(fmt::format("{}not JSON: {}", at, e.what()));
  }
  if (!doc.is_object() || !doc.contains("rows") || !doc["rows"].is_array())
    return bad("the file needs an object with a \"rows\" array");
  if (doc["rows"].size() > kMaxExperimentRows)
    return bad(fmt::format("{} rows: at most {} are read", doc["rows"].size(), kMaxExperimentRows));
  std::string have;
  for (int i = 0; i < robot.n; ++i) have += std::string(i ? ", " : "") + robot.cables[i].name;
  std::vector<ExperimentRow> rows;
  int k = 0;
  for (const json& r : doc["rows"]) {
    ++k;
    // Any type or range error nlohmann finds in a row is that row's refusal, never an abort.
    Result<ExperimentRow> row = bad(fmt::format("row {}: unreadable", k));
    try {
      row = parse_row(r, k, robot, have);
    } catch (const json::exception& e) {
      return bad(fmt::format("row {}: {}", k, e.what()));
    }
    if (!row) return row.error();
    rows.push_back(std::move(row).value());
  }
  if (rows.empty()) return bad("no rows");
  return rows;
}

Result<std::vector<ExperimentRow>> read_experiments(const std::string& path, const Robot& robot) {
  // The size is checked before the file is read (a 77 MB file took 1.35 GB as a JSON tree).
  Result<std::string> text = read_file_capped(path, kMaxExperimentsBytes, "experiments files");
  if (!text) return text.error();
  Result<std::vector<ExperimentRow>> rows = parse_experiments(*text, robot);
  if (!rows) return bad(path + ": " + rows.error().message);
  return rows;
}

}  // namespace cdpr::host
