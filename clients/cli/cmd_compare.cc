// `auvhunt compare`: methods × scenarios under one protocol
// (docs/model.md#evaluation-protocols), one cell per pair, into a folder:
// table.md, table.csv, cells/ (one JSON file per finished cell, so a restarted
// comparison skips what it has), success.png and steps.png (through the
// plotting tool), and trajectories/: one episode of every cell, the same
// episode seed for every method, as JSON, figure and 3D viewer page (auvhunt
// view), and one page per scenario with them all.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "clients/cli/commands.h"
#include "clients/cli/method_eval.h"
#include "clients/cli/policy_flags.h"
#include "clients/cli/server_flags.h"
#include "clients/viewer/viewer_page.h"
#include "common/atomic_file.h"
#include "common/status_macros.h"
#include "nlohmann/json.hpp"
#include "sim/evaluation.h"
#include "sim/outcome.h"
#include "sim/scripted_policy.h"

namespace auvhunt::cli {
namespace {
namespace fs = std::filesystem;

struct CompareOptions {
  std::string methods = "scripted-v1,scripted-v2,ompl-v1,ompl-v2";
  std::string scenarios = "training,test-a,test-b,test-a-current";
  // Every cell's protocol, episodes, batch and servers (method and scenario
  // are the cell's).
  MethodEvalConfig eval;
  std::string out;
  bool plots = true;
  bool quiet = false;
  int trajectory_episode = 0;  // the episode every method's trajectory figure shows
  bool trajectories = true;
};

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "auvhunt compare: %s\n", std::string(status.message()).c_str());
  return 2;
}

// One cell: what a method did on a scenario, episode by episode.
struct Cell {
  std::string method;    // as given
  std::string label;     // a run folder's name, or the policy's
  std::string scenario;  // as given
  std::string scenario_name;
  std::string description;
  double wall_s = 0.0;
  std::vector<sim::EpisodeSummary> episodes;
};

// A method's name in tables: a folder's last component, or the policy.
std::string MethodLabel(const std::string& method) {
  if (!IsActorsFolder(method)) return method;
  fs::path p = fs::path(method).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

// A file-name-safe form of `text`.
std::string Slug(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return out;
}

nlohmann::json CellToJson(const Cell& c, const std::string& protocol) {
  nlohmann::json episodes = nlohmann::json::array();
  for (const auto& e : c.episodes) {
    episodes.push_back({{"episode", e.episode},
                        {"seed", e.seed},
                        {"outcome", sim::OutcomeName(e.outcome)},
                        {"steps", e.steps},
                        {"first_detection_step", e.first_detection_step},
                        {"reward_per_step", e.mean_reward_per_step}});
  }
  return {{"method", c.method},     {"label", c.label},
          {"scenario", c.scenario}, {"scenario_name", c.scenario_name},
          {"protocol", protocol},   {"description", c.description},
          {"wall_s", c.wall_s},     {"episodes", episodes}};
}

absl::StatusOr<Cell> CellFromJson(const nlohmann::json& j) {
  Cell c;
  try {
    c.method = j.at("method").get<std::string>();
    c.label = j.at("label").get<std::string>();
    c.scenario = j.at("scenario").get<std::string>();
    c.scenario_name = j.at("scenario_name").get<std::string>();
    c.description = j.at("description").get<std::string>();
    c.wall_s = j.at("wall_s").get<double>();
    for (const auto& e : j.at("episodes")) {
      sim::EpisodeSummary s;
      s.episode = e.at("episode").get<int64_t>();
      s.seed = e.at("seed").get<uint64_t>();
      const auto outcome = sim::OutcomeFromName(e.at("outcome").get<std::string>());
      if (!outcome) return absl::InvalidArgumentError("unknown outcome");
      s.outcome = *outcome;
      s.steps = e.at("steps").get<int>();
      s.first_detection_step = e.at("first_detection_step").get<int>();
      s.mean_reward_per_step = e.at("reward_per_step").get<double>();
      c.episodes.push_back(s);
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(e.what());
  }
  return c;
}

// Writes `text` to `path` atomically; an error names --out.
absl::Status WriteAtomically(const fs::path& path, const std::string& text) {
  absl::Status s = WriteFileAtomically(path.string(), text);
  if (s.ok()) return s;
  return absl::Status(s.code(), absl::StrCat("--out: ", s.message()));
}

// The median of the capturing episodes' steps (0 when none).
double MedianHuntingSteps(const std::vector<sim::EpisodeSummary>& episodes) {
  std::vector<int> steps;
  for (const auto& e : episodes)
    if (e.outcome == sim::Outcome::kCapture) steps.push_back(e.steps);
  if (steps.empty()) return 0.0;
  std::sort(steps.begin(), steps.end());
  const size_t n = steps.size();
  return n % 2 ? steps[n / 2] : 0.5 * (steps[n / 2 - 1] + steps[n / 2]);
}

std::string TableCsv(const std::vector<Cell>& cells, const std::string& protocol) {
  std::string out = "method,scenario,protocol,episodes,successes,success,low,high";
  for (int k = 0; k < sim::kNumOutcomes; ++k) {
    const auto o = static_cast<sim::Outcome>(k);
    if (o != sim::Outcome::kNone) absl::StrAppend(&out, ",", sim::OutcomeName(o));
  }
  absl::StrAppend(&out,
                  ",min_hunting_steps,mean_hunting_steps,median_hunting_steps,"
                  "mean_steps_from_detection,wall_s\n");
  for (const Cell& c : cells) {
    const sim::EvaluationSummary s = sim::Summarize(c.episodes);
    absl::StrAppendFormat(&out, "%s,%s,%s,%d,%d,%.4f,%.4f,%.4f", c.label, c.scenario_name, protocol,
                          s.success.trials, s.success.successes, s.success.rate, s.success.low,
                          s.success.high);
    for (int k = 0; k < sim::kNumOutcomes; ++k) {
      if (static_cast<sim::Outcome>(k) != sim::Outcome::kNone) {
        absl::StrAppend(&out, ",", s.outcome_counts[k]);
      }
    }
    absl::StrAppendFormat(&out, ",%d,%.1f,%.1f,%.1f,%.1f\n", s.min_hunting_steps,
                          s.mean_hunting_steps, MedianHuntingSteps(c.episodes),
                          s.mean_steps_from_detection, c.wall_s);
  }
  return out;
}

// Success per method (rows) and scenario (columns), in the order given.
std::string SuccessGrid(const std::vector<Cell>& cells) {
  std::vector<std::string> methods, scenarios;
  for (const Cell& c : cells) {
    if (std::find(methods.begin(), methods.end(), c.label) == methods.end()) {
      methods.push_back(c.label);
    }
    if (std::find(scenarios.begin(), scenarios.end(), c.scenario_name) == scenarios.end()) {
      scenarios.push_back(c.scenario_name);
    }
  }
  std::string out = absl::StrCat("| method | ", absl::StrJoin(scenarios, " | "), " |\n|---|");
  for (size_t k = 0; k < scenarios.size(); ++k) out += "---|";
  out += "\n";
  for (const std::string& m : methods) {
    absl::StrAppend(&out, "| ", m, " |");
    for (const std::string& sc : scenarios) {
      auto it = std::find_if(cells.begin(), cells.end(),
                             [&](const Cell& c) { return c.label == m && c.scenario_name == sc; });
      if (it == cells.end()) {
        out += " – |";
        continue;
      }
      const sim::Proportion p = sim::Summarize(it->episodes).success;
      absl::StrAppendFormat(&out, " %.1f %% (%.1f–%.1f) |", 100 * p.rate, 100 * p.low,
                            100 * p.high);
    }
    out += "\n";
  }
  return out;
}

std::string TableMarkdown(const std::vector<Cell>& cells, const std::string& protocol,
                          const std::string& command) {
  std::string out = absl::StrCat("Protocol `", protocol,
                                 "` (docs/model.md#evaluation-protocols), success with its 95 % "
                                 "Wilson interval.\n\n```\n",
                                 command, "\n```\n\n", SuccessGrid(cells), "\n");
  absl::StrAppend(&out,
                  "| method | scenario | success (95 % CI) | episodes ending in | hunting steps "
                  "min / mean / median | from detection |\n|---|---|---|---|---|---|\n");
  for (const Cell& c : cells) {
    const sim::EvaluationSummary s = sim::Summarize(c.episodes);
    std::vector<std::string> ends;
    for (int k = 0; k < sim::kNumOutcomes; ++k) {
      const auto o = static_cast<sim::Outcome>(k);
      if (o != sim::Outcome::kNone && s.outcome_counts[k] > 0) {
        ends.push_back(absl::StrCat(s.outcome_counts[k], " ", sim::OutcomeName(o)));
      }
    }
    const std::string steps =
        s.success.successes > 0
            ? absl::StrFormat("%d / %.1f / %.1f", s.min_hunting_steps, s.mean_hunting_steps,
                              MedianHuntingSteps(c.episodes))
            : "–";
    const std::string detection =
        s.success.successes > 0 ? absl::StrFormat("%.1f", s.mean_steps_from_detection) : "–";
    absl::StrAppendFormat(&out, "| %s | %s | %.1f %% (%.1f–%.1f), %d of %d | %s | %s | %s |\n",
                          c.label, c.scenario_name, 100 * s.success.rate, 100 * s.success.low,
                          100 * s.success.high, s.success.successes, s.success.trials,
                          absl::StrJoin(ends, ", "), steps, detection);
  }
  return out;
}

// Prints "cell i/n: ..., ETA" every few seconds while a cell runs.
class Progress {
 public:
  Progress(int cells, int episodes, bool quiet)
      : cells_(cells), episodes_(episodes), quiet_(quiet) {}
  void StartCell(int index, const std::string& what) {
    index_ = index;
    what_ = what;
    finished_ = 0;
  }
  void operator()(const sim::BatchStep& step) {
    for (const auto& e : step.ended) finished_ += e.episode < episodes_;
    const auto now = Clock::now();
    if (quiet_ || now - last_ <= std::chrono::seconds(5)) return;
    last_ = now;
    const double done = done_cells_ + std::min(1.0, static_cast<double>(finished_) / episodes_);
    const double secs = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "  cell %d/%d %s: %d/%d episodes, ETA %.0f s\n", index_ + 1, cells_,
                 what_.c_str(), std::min(finished_, episodes_), episodes_,
                 done > 0 ? secs / done * (ran_cells_ - done) : 0.0);
  }
  void CellDone(bool ran) { done_cells_ += ran; }
  void SetCellsToRun(int n) { ran_cells_ = n; }

 private:
  using Clock = std::chrono::steady_clock;
  int cells_, episodes_;
  bool quiet_;
  int index_ = 0, finished_ = 0, ran_cells_ = 0;
  double done_cells_ = 0;
  std::string what_;
  Clock::time_point start_ = Clock::now(), last_ = start_;
};

// The cell of (method, scenario): read from `file` when an earlier run of the
// same comparison finished it, else evaluated and written there.
absl::StatusOr<Cell> RunCell(const CompareOptions& opt, const std::string& method,
                             const std::string& scenario, const fs::path& file, Progress* progress,
                             bool* ran) {
  *ran = false;
  if (fs::exists(file)) {
    std::ifstream in(file);
    nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!j.is_discarded() && j.value("protocol", "") == opt.eval.protocol &&
        j.value("method", "") == method && j.value("scenario", "") == scenario &&
        j.value("episodes", nlohmann::json::array()).size() ==
            static_cast<size_t>(opt.eval.episodes)) {
      auto cell = CellFromJson(j);
      if (cell.ok()) return cell;
    }
  }
  MethodEvalConfig config = opt.eval;
  config.method = method;
  config.scenario = scenario;
  const auto start = std::chrono::steady_clock::now();
  auto result = EvaluateMethod(config, [&](const sim::BatchStep& s) { (*progress)(s); });
  if (!result.ok()) {
    return absl::Status(result.status().code(), absl::StrCat(MethodLabel(method), " on ", scenario,
                                                             ": ", result.status().message()));
  }
  Cell cell;
  cell.method = method;
  cell.label = MethodLabel(method);
  cell.scenario = scenario;
  cell.scenario_name = result->scenario_name;
  cell.description = result->description;
  cell.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  cell.episodes = std::move(result->episodes);
  RETURN_IF_ERROR(WriteAtomically(file, CellToJson(cell, opt.eval.protocol).dump() + "\n"));
  *ran = true;
  return cell;
}

// The actors a cell's trajectory figure shows: the method itself, or under
// finetune the team its fine-tuning on `scenario_name` ended with.
std::string TrajectoryMethod(const CompareOptions& opt, const std::string& method,
                             const std::string& scenario_name) {
  if (opt.eval.protocol != "finetune" || !IsActorsFolder(method)) return method;
  return (fs::path(method) / ("finetune-" + scenario_name) / "actors").string();
}

// Records episode opt.trajectory_episode of `cell`'s method, frozen, into
// `file` unless an earlier run did. A fine-tuned team that cannot be run
// (not kept by an older auvhunt, a learned predictor's model not beside it)
// gets a warning and no figure.
absl::Status EnsureTrajectory(const CompareOptions& opt, const Cell& cell, const fs::path& file) {
  if (fs::exists(file)) return absl::OkStatus();
  MethodEvalConfig config = opt.eval;
  config.method = TrajectoryMethod(opt, cell.method, cell.scenario_name);
  config.protocol = "frozen";
  if (config.method != cell.method && !IsActorsFolder(config.method)) {
    std::fprintf(stderr, "auvhunt compare: warning: no trajectory for %s on %s: %s is missing\n",
                 cell.label.c_str(), cell.scenario_name.c_str(), config.method.c_str());
    return absl::OkStatus();
  }
  config.scenario = cell.scenario;
  config.episodes = opt.trajectory_episode + 1;
  config.trajectory_out = file.string();
  config.trajectory_episode = opt.trajectory_episode;
  auto result = EvaluateMethod(config);
  if (!result.ok() && config.method != cell.method) {
    // A fine-tuned team whose predictor's model was not kept beside it.
    std::fprintf(stderr, "auvhunt compare: warning: no trajectory for %s on %s: %s\n",
                 cell.label.c_str(), cell.scenario_name.c_str(),
                 std::string(result.status().message()).c_str());
    return absl::OkStatus();
  }
  if (!result.ok()) {
    return absl::Status(result.status().code(),
                        absl::StrCat(cell.label, " on ", cell.scenario,
                                     ", its trajectory: ", result.status().message()));
  }
  return absl::OkStatus();
}

// Writes `page` from the trajectory files that exist among `files`
// (labelled by `labels`); false when none exists.
absl::StatusOr<bool> WriteViewerPage(const std::vector<fs::path>& files,
                                     const std::vector<std::string>& labels,
                                     const std::string& title, const fs::path& page) {
  std::vector<viewer::ViewerPanel> panels;
  for (size_t i = 0; i < files.size(); ++i) {
    if (!fs::exists(files[i])) continue;
    ASSIGN_OR_RETURN(auto panel, viewer::ReadTrajectoryPanel(files[i].string(), labels[i]));
    panels.push_back(std::move(panel));
  }
  if (panels.empty()) return false;
  ASSIGN_OR_RETURN(const std::string html, viewer::BuildViewerPage(panels, {title}));
  RETURN_IF_ERROR(WriteFileAtomically(page.string(), html));
  return true;
}

// The 3D viewer's pages (auvhunt view) for the recorded trajectories: one per
// cell, and one per scenario with every method side by side when there are
// 2 to viewer::kMaxPanels methods. Returns table.md's section linking them.
absl::StatusOr<std::string> WriteViewerPages(const CompareOptions& opt,
                                             const std::vector<std::string>& methods,
                                             const std::vector<std::string>& scenarios,
                                             const fs::path& dir) {
  std::string rows;
  for (const auto& m : methods) {
    std::string row = absl::StrCat("| ", MethodLabel(m));
    for (const auto& s : scenarios) {
      const std::string name = Slug(MethodLabel(m)) + "__" + Slug(s);
      ASSIGN_OR_RETURN(const bool written,
                       WriteViewerPage({dir / (name + ".json")}, {MethodLabel(m)},
                                       absl::StrCat(MethodLabel(m), " on ", s, ", episode ",
                                                    opt.trajectory_episode),
                                       dir / (name + ".html")));
      absl::StrAppend(
          &row, " | ",
          written ? absl::StrCat("[3D](trajectories/", name, ".html)") : std::string("–"));
    }
    absl::StrAppend(&rows, row, " |\n");
  }
  std::string side_by_side;
  if (methods.size() >= 2 && methods.size() <= static_cast<size_t>(viewer::kMaxPanels)) {
    for (const auto& s : scenarios) {
      std::vector<fs::path> files;
      std::vector<std::string> labels;
      for (const auto& m : methods) {
        files.push_back(dir / (Slug(MethodLabel(m)) + "__" + Slug(s) + ".json"));
        labels.push_back(MethodLabel(m));
      }
      const std::string page = "all__" + Slug(s) + ".html";
      ASSIGN_OR_RETURN(
          const bool written,
          WriteViewerPage(files, labels,
                          absl::StrCat("every method on ", s, ", episode ", opt.trajectory_episode),
                          dir / page));
      if (written) absl::StrAppend(&side_by_side, " [", s, "](trajectories/", page, ")");
    }
  }
  std::string out = absl::StrCat("\n## Episode ", opt.trajectory_episode,
                                 " in the 3D viewer (`auvhunt view`, the same seed for every "
                                 "method)\n\n| method | ",
                                 absl::StrJoin(scenarios, " | "), " |\n|---|");
  for (size_t i = 0; i < scenarios.size(); ++i) absl::StrAppend(&out, "---|");
  absl::StrAppend(&out, "\n", rows);
  if (!side_by_side.empty()) {
    absl::StrAppend(&out, "\nEvery method side by side, in sync:", side_by_side, "\n");
  }
  return out;
}

// Draws success.png and steps.png through the plotting tool; a missing
// matplotlib is a warning, not an error (the tables are written).
void DrawPlots(const fs::path& out) {
  const std::string command = absl::StrCat("/usr/bin/python3 '", AUVHUNT_PLOT_SCRIPT, "' compare '",
                                           out.string(), "' > /dev/null");
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr,
                 "auvhunt compare: warning: the plots were not drawn (python3-matplotlib?); "
                 "the tables are written\n");
  }
}

int RunCompare(const CompareOptions& opt, const std::string& command) {
  const std::vector<std::string> methods = absl::StrSplit(opt.methods, ',', absl::SkipEmpty());
  const std::vector<std::string> scenarios = absl::StrSplit(opt.scenarios, ',', absl::SkipEmpty());
  if (methods.empty()) return Fail(absl::InvalidArgumentError("--methods: none given"));
  if (scenarios.empty()) return Fail(absl::InvalidArgumentError("--scenarios: none given"));
  if (opt.eval.episodes < 1) return Fail(absl::InvalidArgumentError("--episodes: must be >= 1"));
  if (opt.eval.protocol != "frozen" && opt.eval.protocol != "finetune") {
    return Fail(absl::InvalidArgumentError(
        absl::StrCat("--protocol: unknown \"", opt.eval.protocol, "\" (frozen, finetune)")));
  }
  for (const auto& m : methods) {
    if (IsActorsFolder(m)) continue;
    if (auto kind = MethodOfKinds(m, ComparedKinds(), "--methods", "or a run folder"); !kind.ok()) {
      return Fail(kind.status());
    }
  }
  for (size_t i = 0; i < methods.size(); ++i) {
    for (size_t k = 0; k < i; ++k) {
      if (MethodLabel(methods[i]) == MethodLabel(methods[k])) {
        return Fail(absl::InvalidArgumentError(
            absl::StrCat("--methods: \"", methods[k], "\" and \"", methods[i], "\" share the name ",
                         MethodLabel(methods[i]), " in tables (give the folders other names)")));
      }
    }
  }
  if (opt.trajectory_episode < 0 || opt.trajectory_episode >= opt.eval.episodes) {
    return Fail(absl::InvalidArgumentError(absl::StrCat(
        "--trajectory-episode: must be in [0, --episodes) = [0, ", opt.eval.episodes, ")")));
  }
  const fs::path out(opt.out), cells_dir = out / "cells", trajectories_dir = out / "trajectories";
  std::error_code ec;
  fs::create_directories(cells_dir, ec);
  if (!ec && opt.trajectories) fs::create_directories(trajectories_dir, ec);
  if (ec) return Fail(absl::InternalError(absl::StrCat("--out: ", opt.out, ": ", ec.message())));
  Progress progress(static_cast<int>(methods.size() * scenarios.size()), opt.eval.episodes,
                    opt.quiet);
  int to_run = 0;
  for (const auto& m : methods)
    for (const auto& s : scenarios)
      to_run += !fs::exists(cells_dir / (Slug(MethodLabel(m)) + "__" + Slug(s) + ".json"));
  progress.SetCellsToRun(to_run);
  std::vector<Cell> cells;
  int index = 0;
  for (const auto& m : methods) {
    for (const auto& s : scenarios) {
      const std::string name = Slug(MethodLabel(m)) + "__" + Slug(s) + ".json";
      progress.StartCell(index++, MethodLabel(m) + " on " + s);
      bool ran = false;
      auto cell = RunCell(opt, m, s, cells_dir / name, &progress, &ran);
      if (!cell.ok()) return Fail(cell.status());
      if (opt.trajectories) {
        if (auto t = EnsureTrajectory(opt, *cell, trajectories_dir / name); !t.ok()) return Fail(t);
      }
      progress.CellDone(ran);
      const sim::Proportion p = sim::Summarize(cell->episodes).success;
      if (!opt.quiet) {
        std::fprintf(stderr, "%s %s on %s: %.1f %% (%d of %d)\n", ran ? "done" : "kept",
                     cell->label.c_str(), cell->scenario_name.c_str(), 100 * p.rate, p.successes,
                     p.trials);
      }
      cells.push_back(*std::move(cell));
    }
  }
  if (auto s = WriteAtomically(out / "table.csv", TableCsv(cells, opt.eval.protocol)); !s.ok())
    return Fail(s);
  std::string table = TableMarkdown(cells, opt.eval.protocol, command);
  if (opt.trajectories) {
    auto pages = WriteViewerPages(opt, methods, scenarios, trajectories_dir);
    if (!pages.ok()) return Fail(pages.status());
    table += *pages;
  }
  if (auto s = WriteAtomically(out / "table.md", table); !s.ok()) return Fail(s);
  if (opt.plots) DrawPlots(out);
  std::printf("%s", table.c_str());
  return 0;
}

}  // namespace

void AddCompareCommand(CLI::App* app, int* exit_code) {
  auto opt = std::make_shared<CompareOptions>();
  auto* cmp = app->add_subcommand(
      "compare",
      "Evaluate methods on scenarios under one protocol: table.md, table.csv, success.png, "
      "steps.png in --out (a restarted comparison keeps the cells it finished)");
  ReadsEarlierPolicyNames(
      cmp->add_option("--methods", opt->methods,
                      "comma-separated: " + MethodHelp(ComparedKinds()) +
                          " | a run folder (a run names its algorithm and predictor)"))
      ->capture_default_str();
  cmp->add_option("--scenarios", opt->scenarios,
                  "comma-separated: scenario names, layout files, gen:SEED:COUNT sets, folders")
      ->capture_default_str();
  cmp->add_option("--protocol", opt->eval.protocol,
                  "frozen (deterministic, no learning) | finetune (run folders keep learning, "
                  "docs/model.md#evaluation-protocols; the scripted and OMPL hunters only run "
                  "frozen)")
      ->capture_default_str();
  cmp->add_option("--episodes", opt->eval.episodes, "episodes per cell")->capture_default_str();
  cmp->add_option("--envs", opt->eval.envs, "episodes stepped together")->capture_default_str();
  cmp->add_option("--threads", opt->eval.threads, "threads stepping the batch")
      ->capture_default_str();
  AddBackendFlag(cmp, &opt->eval.backend);
  cmp->add_option("--server", opt->eval.server, "evaluate in remote worlds ADDR[,ADDR]");
  AddServerSecurityFlags(cmp, &opt->eval.security);
  cmp->add_option("--out", opt->out, "output folder")->required();
  cmp->add_flag("!--no-plots", opt->plots, "write the tables only");
  cmp->add_option("--trajectory-episode", opt->trajectory_episode,
                  "the episode (same seed for every method) each method's trajectory figure "
                  "shows, run frozen; under finetune, by the team fine-tuning ended with")
      ->capture_default_str();
  cmp->add_flag("!--no-trajectories", opt->trajectories,
                "record no trajectories (trajectories/METHOD__SCENARIO.json, .png and .html)");
  cmp->add_flag("-q,--quiet", opt->quiet, "no progress lines");
  cmp->callback([=]() {
    // The command as typed, written above the table.
    *exit_code = RunCompare(*opt, "auvhunt compare --methods " + opt->methods + " --scenarios " +
                                      opt->scenarios + " --protocol " + opt->eval.protocol +
                                      " --episodes " + std::to_string(opt->eval.episodes));
  });
}

}  // namespace auvhunt::cli
