// `auvhunt layout generate`: reproducible random layouts
// (docs/layouts.md#generated-layouts).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_format.h"
#include "clients/cli/commands.h"
#include "geometry/layout_generator.h"
#include "geometry/obstacle_field.h"

namespace auvhunt::cli {
namespace {

// Flags of `layout generate`.
struct GenerateFlags {
  int64_t seed = 3000000;
  int count = 1;
  std::string out;
  geometry::LayoutGeneratorConfig config;
  geometry::ObstacleFieldConfig field = [] {
    geometry::ObstacleFieldConfig f;
    f.count = 0;  // no field unless --field asks for one
    return f;
  }();
  bool quiet = false;
};

// A generator error as the user typed it: its leading field as the flag
// ("max_reach_ratio: ..." -> "--max-reach-ratio: ...").
std::string AsFlagError(const absl::Status& status) {
  std::string message(status.message());
  const size_t colon = message.find(':');
  for (size_t i = 0; i < colon && i < message.size(); ++i) {
    if (message[i] == '_') message[i] = '-';
  }
  return "--" + message;
}

// The file name of layout `seed` in an output folder.
std::string LayoutFileName(uint64_t seed) { return absl::StrFormat("gen-%d.json", seed); }

int RunGenerate(const GenerateFlags& flags) {
  if (flags.seed < 0) {
    std::fprintf(stderr, "auvhunt layout generate: --seed must be >= 0, got %lld\n",
                 static_cast<long long>(flags.seed));
    return 2;
  }
  if (flags.count < 1 || flags.count > 10000) {
    std::fprintf(stderr, "auvhunt layout generate: --count must be in [1, 10000], got %d\n",
                 flags.count);
    return 2;
  }
  if (absl::Status s = geometry::ValidateGeneratorConfig(flags.config); !s.ok()) {
    std::fprintf(stderr, "auvhunt layout generate: %s\n", AsFlagError(s).c_str());
    return 2;
  }
  // Every layout first, so a seed that fails leaves nothing half-written.
  std::vector<geometry::GeneratedLayout> layouts;
  for (int k = 0; k < flags.count; ++k) {
    const uint64_t seed = static_cast<uint64_t>(flags.seed) + k;
    auto generated = geometry::GenerateLayout(seed, flags.config);
    if (!generated.ok()) {
      std::fprintf(stderr, "auvhunt layout generate: %s\n",
                   AsFlagError(generated.status()).c_str());
      return 1;
    }
    if (flags.field.count > 0) {
      // The field's own seed stream: the same base layout with or without it.
      auto dense =
          geometry::AddObstacleField(generated->layout, flags.field, seed ^ 0x9e3779b97f4a7c15ull);
      if (!dense.ok()) {
        // The field's errors name its config fields: as the flags.
        std::string message(dense.status().message());
        for (const auto& [field, flag] : {std::pair<std::string, std::string>{"count", "--field"},
                                          {"width_m", "--field-width"},
                                          {"length_m", "--field-length"}}) {
          if (message.rfind(field + ":", 0) == 0) message = flag + message.substr(field.size());
        }
        std::fprintf(stderr, "auvhunt layout generate: %s\n", message.c_str());
        return dense.status().code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
      }
      generated->layout = *std::move(dense);
    }
    layouts.push_back(*std::move(generated));
  }
  std::error_code error;
  std::filesystem::create_directories(flags.out, error);
  if (error) {
    std::fprintf(stderr, "auvhunt layout generate: --out %s: %s\n", flags.out.c_str(),
                 error.message().c_str());
    return 1;
  }
  for (int k = 0; k < flags.count; ++k) {
    const uint64_t seed = static_cast<uint64_t>(flags.seed) + k;
    const std::string path = (std::filesystem::path(flags.out) / LayoutFileName(seed)).string();
    std::ofstream file(path, std::ios::trunc);
    file << geometry::LayoutToJson(layouts[k].layout) << "\n";
    if (!file) {
      std::fprintf(stderr, "auvhunt layout generate: --out: cannot write %s\n", path.c_str());
      return 1;
    }
    if (!flags.quiet) {
      std::printf("%s  reach ratio %.3f (hunter %d slowest, %.1f of %.1f s)  %d tries\n",
                  path.c_str(), layouts[k].reach.ratio, layouts[k].reach.slowest_hunter,
                  layouts[k].reach.hunter_times_s[layouts[k].reach.slowest_hunter],
                  layouts[k].reach.escape_time_s, layouts[k].tries);
    }
  }
  return 0;
}

}  // namespace

void AddLayoutGenerateCommand(CLI::App* layout, int* exit_code) {
  auto flags = std::make_shared<GenerateFlags>();
  auto* generate = layout->add_subcommand(
      "generate",
      "Write COUNT generated layouts gen-SEED.json … (deterministic per seed, the same on every "
      "machine; each within --max-reach-ratio; docs/layouts.md#generated-layouts)");
  generate->add_option("--seed", flags->seed, "first layout seed (training sets from 3000000)")
      ->capture_default_str();
  generate->add_option("--count", flags->count, "layouts, seeds SEED … SEED+COUNT-1, [1, 10000]")
      ->capture_default_str();
  generate->add_option("--out", flags->out, "output folder (created)")->required();
  generate->add_option("--hunters", flags->config.hunters, "hunters per layout, [1, 64]")
      ->capture_default_str();
  generate->add_option("--obstacles", flags->config.obstacles, "rect obstacles per layout, [0, 64]")
      ->capture_default_str();
  generate
      ->add_option("--max-reach-ratio", flags->config.max_reach_ratio,
                   "keep only layouts at or below this reach ratio, (0, 1]")
      ->capture_default_str();
  generate->add_option("--current", flags->config.current,
                       "current preset at 0.5 m/s: paper_current | uniform_all | shear (default: "
                       "still water)");
  generate
      ->add_option("--field", flags->field.count,
                   "add a dense field of this many thin full-depth boxes to each layout (0 = none; "
                   "at most 4096 obstacles in all), for large layouts (docs/layouts.md)")
      ->capture_default_str();
  generate->add_option("--field-width", flags->field.width_m, "the field's boxes' thin side (m)")
      ->capture_default_str();
  generate->add_option("--field-length", flags->field.length_m, "their long side (m)")
      ->capture_default_str();
  generate->add_flag("-q,--quiet", flags->quiet, "print nothing on success");
  generate->callback([=]() { *exit_code = RunGenerate(*flags); });
}

}  // namespace auvhunt::cli
