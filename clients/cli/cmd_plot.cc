// `auvhunt plot`: draws a trajectory file (top and 3D views) or training
// curves through the Python plotting tool on Debian's matplotlib.
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "clients/cli/commands.h"

namespace auvhunt::cli {
namespace {

std::string PlotScript() {
  if (const char* s = std::getenv("AUVHUNT_PLOT_SCRIPT"); s != nullptr && *s != '\0') return s;
  return AUVHUNT_PLOT_SCRIPT;
}

int RunPlot(const std::string& input, const std::string& out, const std::string& title) {
  namespace fs = std::filesystem;
  std::vector<std::string> args = {"/usr/bin/python3", PlotScript()};
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    // A training run's folder: its metrics log.
    std::string log;
    for (const char* name : {"metrics.csv", "metrics.jsonl"}) {
      if (fs::exists(fs::path(input) / name)) {
        log = (fs::path(input) / name).string();
        break;
      }
    }
    if (log.empty()) {
      std::fprintf(stderr, "auvhunt plot: %s holds no metrics.csv or metrics.jsonl\n",
                   input.c_str());
      return 1;
    }
    args.insert(args.end(), {"training", log});
  } else if (input.size() > 5 && input.substr(input.size() - 5) == ".json") {
    args.insert(args.end(), {"trajectory", input});
  } else {
    args.insert(args.end(), {"training", input});
  }
  args.insert(args.end(), {"--out", out});
  if (!title.empty()) args.insert(args.end(), {"--title", title});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(argv[0], argv.data());
    std::fprintf(stderr, "auvhunt plot: cannot run %s (install python3-matplotlib)\n", argv[0]);
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    std::printf("wrote %s\n", out.c_str());
    return 0;
  }
  return 1;
}

}  // namespace

void AddPlotCommand(CLI::App* app, int* exit_code) {
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto title = std::make_shared<std::string>();
  auto* plot = app->add_subcommand(
      "plot", "Draw a trajectory (.json: top and 3D views) or training curves (run folder or log)");
  plot->add_option("INPUT", *input, "trajectory .json, training run folder, or metrics log")
      ->required();
  plot->add_option("--out", *out, "output image (.png or .svg)")->required();
  plot->add_option("--title", *title, "extra title line");
  plot->callback([=]() { *exit_code = RunPlot(*input, *out, *title); });
}

}  // namespace auvhunt::cli
