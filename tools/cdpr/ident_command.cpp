// `cdpr ident`: the robot's parameters from measured cable lengths and natural frequencies (Ceres),
// the identified robot as a robot file (--out), and with --folds K the K-fold cross-validation of
// the held-out frequencies beside the initial robot's. --select chooses the tiers (from --params) and
// the prior scale by an inner cross-validation; --nested-folds K measures that whole procedure on
// outer folds it never selected on.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "cdpr/host/config/robot_file.hpp"
#include "cdpr/host/identification/experiment_rows.hpp"
#include "cdpr/host/identification/identification.hpp"
#include "cdpr/host/identification/nested_cross_validation.hpp"
#include "cdpr/host/io/atomic_file.hpp"

namespace cdpr::cli {
namespace {

struct IdentOptions {
  std::string robot, experiments, out, out_experiments, params = "com,inertia,gravity,offsets";
  double sigma_f = 0.03, sigma_rel = 0.0, prior_scale = 1.0, huber = 0.0;
  int folds = 0, max_iterations = 50;
  unsigned seed = 1;
  bool force = false;
  // Model selection (--select, --nested-folds).
  bool select = false;
  int nested_folds = 0, inner_folds = 4;
  std::vector<double> prior_scales = host::SelectionSettings{}.prior_scales;
  std::string criterion = "mean+max";
  double min_gain = host::SelectionSettings{}.min_gain;
  Output output;
};

// What a run computes, before any of it is written.
struct IdentRun {
  host::RobotFile file;  // (its sim section is kept in --out)
  std::vector<host::ExperimentRow> rows;
  host::IdentSettings settings;
  host::IdentResult result;
  host::CrossValidation cv;
  host::SelectionSettings selection_settings;
  host::ModelSelection selection;  // with --select or --nested-folds: what the fit written uses
  host::NestedCrossValidation nested;
};

bool selecting(const IdentOptions& o) {
  return o.select || o.nested_folds > 0;
}

// --select: the tiers and prior scale of the fit chosen by the inner cross-validation of every row;
// --nested-folds: the same procedure measured on outer folds.
host::Error select_and_validate(const IdentOptions& o, IdentRun& x) {
  const Robot& robot = x.file.robot;
  host::SelectionSettings& sel = x.selection_settings;
  sel.pool = x.settings.tiers;
  sel.prior_scales = o.prior_scales;
  sel.inner_folds = o.inner_folds;
  sel.min_gain = o.min_gain;
  host::Result<host::SelectionCriterion> c = host::parse_criterion(o.criterion);
  if (!c) return c.error();
  sel.criterion = *c;
  host::IdentSettings quiet = x.settings;
  quiet.progress = nullptr;
  std::fprintf(stderr, "ident: selecting tiers and prior scale by %d-fold cross-validation of %zu rows\n",
               o.inner_folds, x.rows.size());
  host::Result<host::ModelSelection> chosen = host::select_model(robot, x.rows, quiet, sel, o.seed);
  if (!chosen) return {chosen.error().status, "model selection: " + chosen.error().message};
  x.selection = std::move(chosen).value();
  x.settings.tiers = x.selection.tiers;
  x.settings.prior_scale = x.selection.prior_scale;
  if (o.nested_folds > 0) {
    std::fprintf(stderr, "ident: nested cross-validation, %d outer folds\n", o.nested_folds);
    host::Result<host::NestedCrossValidation> n =
        host::nested_cross_validate(robot, x.rows, quiet, sel, o.nested_folds, o.seed);
    if (!n) return {n.error().status, "nested cross-validation: " + n.error().message};
    x.nested = std::move(n).value();
  }
  return host::Error::ok();
}

host::Error compute(const IdentOptions& o, IdentRun& x) {
  host::Result<host::RobotFile> file = host::load_robot_file(o.robot);
  if (!file) return file.error();
  x.file = std::move(file).value();
  const Robot& robot = x.file.robot;
  for (const std::string& w : x.file.warnings) std::fprintf(stderr, "warning: %s: %s\n", o.robot.c_str(), w.c_str());
  host::Result<std::vector<host::ExperimentRow>> rows = host::read_experiments(o.experiments, robot);
  if (!rows) return rows.error();
  x.rows = std::move(rows).value();
  host::Result<std::vector<host::Tier>> tiers = host::parse_tiers(o.params);
  if (!tiers) return tiers.error();
  host::IdentSettings& s = x.settings;
  s.tiers = *tiers;
  s.sigma_f = o.sigma_f;
  s.prior_scale = o.prior_scale;
  s.huber = o.huber;
  s.sigma_rel = o.sigma_rel;
  s.max_iterations = o.max_iterations;
  s.progress = [](int it, double cost) { std::fprintf(stderr, "ident: iteration %d, cost %.6g\n", it, cost); };
  if (selecting(o))
    if (const host::Error e = select_and_validate(o, x)) return {e.status, e.message + ": " + status_message(e.status)};
  if (const host::Error e = host::identify(robot, x.rows, s, x.result))
    return {e.status, e.message + ": " + status_message(e.status)};
  if (o.folds > 0) {
    host::IdentSettings quiet = s;
    quiet.progress = nullptr;
    host::Result<host::CrossValidation> cv = host::cross_validate(robot, x.rows, quiet, o.folds, o.seed);
    if (!cv) {
      const host::Error& e = cv.error();
      return {e.status, "cross-validation: " + e.message + ": " + status_message(e.status)};
    }
    x.cv = std::move(cv).value();
  }
  return host::Error::ok();
}

// The identified robot, written whole (temporary name, fsync, rename). Onto its own --robot (with
// --force) only the changed numbers are rewritten, so the file's comments stay; where that cannot
// be done the whole file is rewritten and `note` says that its comments are gone.
host::Error write_robot(const IdentOptions& o, const IdentRun& x, std::string& note) {
  const auto* sim = x.file.has_sim ? &x.file.sim : nullptr;
  if (host::same_file(o.out, o.robot)) {
    host::Result<std::string> text = host::read_file_capped(o.robot, 1 << 20, "robot files");
    if (!text) return text.error();
    host::Result<std::string> edited = host::update_robot_yaml(*text, x.file, x.result.robot);
    if (edited) {
      note = "only the identified values were rewritten: comments and layout kept";
      return host::write_file_atomic(o.out, *edited);
    }
    note = "comments and layout of " + o.robot + " are NOT kept (" + edited.error().message +
           "): the whole file was rewritten";
  }
  return host::write_file_atomic(
      o.out, fmt::format("# identified by cdpr ident from {} ({} rows, params {}); length offsets added to each "
                         "winch's length_offset\n",
                         o.experiments, x.rows.size(), host::tiers_label(x.settings.tiers)) +
                 host::robot_to_yaml(x.result.robot, sim));
}

// With the offsets identified, --out's encoder zeros hold them: a length measured through the old
// zeros is δ short of what the new file's zeros give the same counts. The experiments are written
// again beside --out with every length re-expressed (l + δ of its cable), so that `cdpr freq
// --lengths` on the identified robot is given lengths of its own map, never the old ones.
std::string rows_path(const IdentOptions& o) {
  if (!o.out_experiments.empty()) return o.out_experiments;
  const std::string stem =
      o.out.size() > 5 && o.out.compare(o.out.size() - 5, 5, ".yaml") == 0 ? o.out.substr(0, o.out.size() - 5) : o.out;
  return stem + ".experiments.json";
}

host::Error write_rows(const IdentOptions& o, const IdentRun& x, const std::string& path) {
  host::Result<std::string> text =
      host::read_file_capped(o.experiments, host::kMaxExperimentsBytes, "experiments files");
  if (!text) return text.error();
  nlohmann::json doc = nlohmann::json::parse(*text, nullptr, false);  // read once already: it parses
  if (!doc.is_object() || !doc.contains("rows") || doc["rows"].size() != x.rows.size())
    return {Status::kInvalidArgument, o.experiments + ": changed while it was read"};
  const std::vector<double>& delta = x.result.offsets;
  for (std::size_t k = 0; k < x.rows.size(); ++k) {
    const host::ExperimentRow& row = x.rows[k];
    nlohmann::json l = nlohmann::json::array();
    for (int c = 0; c < row.n_cables; ++c) l.push_back(row.lengths[c] + delta[row.cables[c]]);
    doc["rows"][k]["l"] = l;
  }
  doc["lengths_map"] = fmt::format(
      "re-expressed by cdpr ident for {}: each length + the offset identified for its cable (its new encoder zero)",
      o.out);
  return host::write_file_atomic(path, doc.dump(2) + "\n");
}

nlohmann::json cross_validation_json(const std::vector<host::ExperimentRow>& rows, const host::CrossValidation& cv) {
  nlohmann::json a = nlohmann::json::array();
  for (const host::ArchitectureError& e : cv.architectures)
    a.push_back({{"cables", e.cables},
                 {"measured", e.measured},
                 {"mean_initial_pct", e.mean_initial},
                 {"max_initial_pct", e.max_initial},
                 {"mean_identified_pct", e.mean_identified},
                 {"max_identified_pct", e.max_identified}});
  nlohmann::json held = nlohmann::json::array();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    nlohmann::json fi = nlohmann::json::array(), fp = nlohmann::json::array();
    for (double v : cv.initial[k]) fi.push_back(number_or_null(v));
    for (double v : cv.predicted[k]) fp.push_back(number_or_null(v));
    held.push_back({{"row", rows[k].row},
                    {"exp", rows[k].exp},
                    {"cables", rows[k].n_cables},
                    {"fold", cv.fold_of[k] + 1},
                    {"mode", rows[k].mode},
                    {"f_exp", rows[k].f_exp},
                    {"f_initial", fi},
                    {"f_identified", fp}});
  }
  return {{"rows", held},
          {"folds", cv.folds},
          {"seed", cv.seed},
          {"fold_of", cv.fold_of},
          {"architectures", a},
          {"mean_initial_pct", cv.mean_initial},
          {"mean_identified_pct", cv.mean_identified},
          {"max_initial_pct", cv.max_initial},
          {"max_identified_pct", cv.max_identified},
          {"notes", cv.notes}};
}

nlohmann::json tiers_json(const std::vector<host::Tier>& tiers) {
  nlohmann::json t = nlohmann::json::array();
  for (host::Tier tier : tiers) t.push_back(host::tier_name(tier));
  return t;
}

nlohmann::json selection_json(const host::ModelSelection& m) {
  nlohmann::json tried = nlohmann::json::array();
  for (const host::CandidateScore& c : m.tried)
    tried.push_back({{"tiers", tiers_json(c.tiers)},
                     {"prior_scale", c.prior_scale},
                     {"mean_pct", number_or_null(c.mean)},
                     {"max_pct", number_or_null(c.max)},
                     {"score", number_or_null(c.score)},
                     {"note", c.note}});
  return {{"tiers", tiers_json(m.tiers)}, {"prior_scale", m.prior_scale}, {"score", m.score}, {"tried", tried}};
}

nlohmann::json nested_json(const IdentOptions& o, const IdentRun& x) {
  nlohmann::json j = cross_validation_json(x.rows, x.nested.outer);
  j["inner_folds"] = o.inner_folds;
  j["criterion"] = o.criterion;
  nlohmann::json folds = nlohmann::json::array();
  for (const host::OuterFold& f : x.nested.folds) {
    nlohmann::json held = nlohmann::json::array();
    for (int r : f.held_out) held.push_back(x.rows[r].row);
    nlohmann::json s = selection_json(f.selection);
    s["fold"] = f.fold + 1;
    s["inner_rows"] = f.inner_rows.size();
    s["held_out_rows"] = held;
    folds.push_back(s);
  }
  j["selections"] = folds;
  return j;
}

nlohmann::json ident_json(const IdentOptions& o, const IdentRun& x) {
  const host::IdentResult& r = x.result;
  nlohmann::json j;
  j["status"] = "ok";
  j["error"] = "";
  j["termination"] = r.termination;
  j["iterations"] = r.iterations;
  j["initial_cost"] = r.initial_cost;
  j["final_cost"] = r.final_cost;
  j["residuals"] = r.residuals;
  j["dropped"] = r.dropped;
  j["chi2_reduced"] = r.chi2_reduced;
  nlohmann::json p = nlohmann::json::array();
  for (const host::ParameterEstimate& e : r.parameters)
    p.push_back({{"name", e.name}, {"initial", e.initial}, {"value", e.value}, {"sigma", number_or_null(e.sigma)}});
  j["parameters"] = p;
  nlohmann::json c = nlohmann::json::array();
  for (int i = 0; i < r.correlation.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < r.correlation.cols(); ++k) row.push_back(number_or_null(r.correlation(i, k)));
    c.push_back(row);
  }
  j["correlation"] = c;
  j["singular_values"] = to_json_vector(r.singular_values);
  j["weakest_direction"] = r.weakest_direction;
  j["unobservable"] = r.unobservable;
  j["length_offsets"] = r.offsets;
  if (!o.out.empty()) j["out"] = o.out;
  if (o.folds > 0) j["cross_validation"] = cross_validation_json(x.rows, x.cv);
  if (selecting(o)) {
    j["selection"] = selection_json(x.selection);
    j["selection"]["criterion"] = o.criterion;
    j["selection"]["inner_folds"] = o.inner_folds;
  }
  if (o.nested_folds > 0) j["nested_cross_validation"] = nested_json(o, x);
  return j;
}

void print_ident_text(const IdentOptions& o, const IdentRun& x) {
  const host::IdentResult& r = x.result;
  std::printf("identified %s from %zu rows (%d frequency residuals, %d dropped as ambiguous), params %s%s\n",
              x.file.robot.name, x.rows.size(), r.residuals, r.dropped, host::tiers_label(x.settings.tiers).c_str(),
              selecting(o) ? (" (selected from " + o.params + ")").c_str() : "");
  std::printf("Ceres: %s after %d iterations, cost %.6g -> %.6g; reduced chi2 of the data %.3f (sigma_f %.3g Hz)\n",
              r.termination.c_str(), r.iterations, r.initial_cost, r.final_cost, r.chi2_reduced, x.settings.sigma_f);
  std::printf("  %-22s %14s %14s %12s\n", "parameter", "initial", "identified", "+-1 sigma");
  for (const host::ParameterEstimate& e : r.parameters)
    std::printf("  %-22s %14.6g %14.6g %12.3g\n", e.name.c_str(), e.initial, e.value, e.sigma);
  std::printf(
      "sigma: from ceres::Covariance (DENSE_SVD) of the whitened residuals and priors, scaled by sqrt(reduced chi2) "
      "when it is above 1\n");
  std::printf("singular values of the data Jacobian (columns scaled by the priors' sigma):");
  for (int i = 0; i < r.singular_values.size(); ++i) std::printf(" %.3g", r.singular_values[i]);
  std::printf("\nweakest direction: %s\n", r.weakest_direction.c_str());
  for (const std::string& u : r.unobservable) std::printf("unobservable: %s\n", u.c_str());
  bool strong = false;
  for (int i = 0; i < r.correlation.rows(); ++i)
    for (int k = i + 1; k < r.correlation.cols(); ++k)
      if (std::fabs(r.correlation(i, k)) > 0.9) {
        if (!strong) std::printf("strongly correlated (|r| > 0.9):\n");
        strong = true;
        std::printf("  %s ~ %s: %+.3f\n", r.parameters[i].name.c_str(), r.parameters[k].name.c_str(),
                    r.correlation(i, k));
      }
  if (o.folds > 0) {
    const host::CrossValidation& cv = x.cv;
    std::printf("%d-fold cross-validation (seed %u), held-out |f_model - f_exp| / f_exp:\n", cv.folds, cv.seed);
    for (const host::ArchitectureError& e : cv.architectures)
      std::printf(
          "  %d cables (%3d frequencies): initial mean %.2f %% max %.2f %% | identified mean %.2f %% max %.2f %%\n",
          e.cables, e.measured, e.mean_initial, e.max_initial, e.mean_identified, e.max_identified);
    std::printf("  all: initial %.2f %%, identified %.2f %%\n", cv.mean_initial, cv.mean_identified);
  }
  if (selecting(o))
    std::printf("selected by %d-fold cross-validation (%s): tiers %s, prior scale %g (score %.3f)\n", o.inner_folds,
                o.criterion.c_str(), host::tiers_label(x.selection.tiers).c_str(), x.selection.prior_scale,
                x.selection.score);
  if (o.nested_folds > 0) {
    const host::CrossValidation& cv = x.nested.outer;
    std::printf("nested cross-validation (%d outer folds, %d inner, seed %u), held-out |f_model - f_exp| / f_exp:\n",
                cv.folds, o.inner_folds, cv.seed);
    for (const host::OuterFold& f : x.nested.folds)
      std::printf("  fold %d: %zu held out, chose %s at prior scale %g\n", f.fold + 1, f.held_out.size(),
                  host::tiers_label(f.selection.tiers).c_str(), f.selection.prior_scale);
    for (const host::ArchitectureError& e : cv.architectures)
      std::printf(
          "  %d cables (%3d frequencies): initial mean %.2f %% max %.2f %% | identified mean %.2f %% max %.2f %%\n",
          e.cables, e.measured, e.mean_initial, e.max_initial, e.mean_identified, e.max_identified);
    std::printf("  all: initial mean %.2f %% max %.2f %%, identified mean %.2f %% max %.2f %%\n", cv.mean_initial,
                cv.max_initial, cv.mean_identified, cv.max_identified);
  }
  if (!o.out.empty()) std::printf("wrote %s\n", o.out.c_str());
}

int run(const IdentOptions& o) {
  // Before the work: an --out onto an input is refused (onto --robot, unless --force).
  if (const host::Error e = host::refuse_output_onto_input({"--out", o.out}, {{"--experiments", o.experiments}}, false))
    return fail(o.output, e);
  if (const host::Error e = host::refuse_output_onto_input({"--out", o.out}, {{"--robot", o.robot}}, o.force))
    return fail(o.output, e);
  if (!o.out.empty())
    if (const host::Error e = host::refuse_output_onto_input(
            {"--out-experiments", rows_path(o)}, {{"--experiments", o.experiments}, {"--robot", o.robot}}, false))
      return fail(o.output, e);
  IdentRun x;
  if (const host::Error e = compute(o, x)) return fail(o.output, e);
  std::string note, rows_out;
  if (!o.out.empty()) {
    if (const host::Error e = write_robot(o, x, note)) return fail(o.output, e);
    const std::vector<double>& d = x.result.offsets;
    if (std::any_of(d.begin(), d.end(), [](double v) { return v != 0.0; })) {  // the offsets tier was fitted
      rows_out = rows_path(o);
      if (const host::Error e = write_rows(o, x, rows_out)) return fail(o.output, e);
    }
  }
  if (!note.empty()) std::fprintf(stderr, "note: %s: %s\n", o.out.c_str(), note.c_str());
  if (o.output.json) {
    nlohmann::json j = ident_json(o, x);
    if (!note.empty()) j["out_note"] = note;
    if (!rows_out.empty()) j["out_experiments"] = rows_out;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_ident_text(o, x);
    if (!rows_out.empty())
      std::printf(
          "wrote %s: the experiments' lengths through %s's encoder zeros (give these to cdpr freq --lengths "
          "on it; the old ones are short by the offsets)\n",
          rows_out.c_str(), o.out.c_str());
  }
  return 0;
}

}  // namespace

void add_ident_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<IdentOptions>();
  CLI::App* cmd =
      app.add_subcommand("ident", "identify the robot's parameters from measured lengths and frequencies (Ceres)");
  cmd->add_option("--robot", o->robot, "robot file (YAML) with every cable the experiments use")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--experiments", o->experiments,
         "experiments (JSON: rows with cables, l, f_exp; at most 8 MiB and 10000 rows, refused before reading)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--params", o->params, "tiers: com,inertia,gravity,mass,offsets,attachments,pulleys,radii")
      ->capture_default_str();
  cmd->add_option("--sigma-f", o->sigma_f, "sigma of a measured frequency (Hz)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--prior-scale", o->prior_scale, "every prior's sigma x this (large: nearly free)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--sigma-rel", o->sigma_rel, "relative sigma of a measured frequency (x f_exp; replaces --sigma-f)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--huber", o->huber, "robust loss: Huber at this many sigma_f (0: least squares)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--folds", o->folds, "K-fold cross-validation of the held-out rows")->check(CLI::Range(2, 1000));
  cmd->add_flag("--select", o->select,
                "choose the tiers to fit (a subset of --params) and the prior scale by cross-validation "
                "(--inner-folds) of the rows; a tier that does not lower the held-out criterion is not fitted");
  cmd->add_option("--nested-folds", o->nested_folds,
                  "nested cross-validation: on each of K outer folds the selection of --select runs on the "
                  "training rows alone; the outer held-out rows measure it (implies --select for --out)")
      ->check(CLI::Range(2, 1000));
  cmd->add_option("--inner-folds", o->inner_folds, "the selection's cross-validation folds")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  cmd->add_option("--prior-scales", o->prior_scales, "the selection's grid of --prior-scale values")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--criterion", o->criterion,
                  "what the selection minimises over the inner held-out frequencies: mean, max, mean+max, "
                  "arch-mean+max (mean + max per architecture, averaged over them)")
      ->check(CLI::IsMember({"mean", "max", "mean+max", "arch-mean+max"}))
      ->capture_default_str();
  cmd->add_option("--min-gain", o->min_gain,
                  "a tier or scale is taken only if it lowers the criterion by this fraction")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "the folds' shuffle")->capture_default_str();
  cmd->add_option("--max-iterations", o->max_iterations, "Ceres iterations")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--out", o->out,
                  "the identified robot file to write (temporary name, fsync, rename); onto --robot only with --force, "
                  "and then only the identified numbers are rewritten (comments kept)");
  cmd->add_option(
      "--out-experiments", o->out_experiments,
      "with the offsets identified: the experiments with their lengths re-expressed through --out's encoder "
      "zeros (default: --out with .experiments.json for .yaml)");
  cmd->add_flag("--force", o->force, "let --out replace --robot (never --experiments)");
  cmd->add_flag("--json", o->output.json, "machine-readable output");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace cdpr::cli
