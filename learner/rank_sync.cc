#include "learner/rank_sync.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "nlohmann/json.hpp"

namespace auvhunt::learner {
namespace fs = std::filesystem;

absl::StatusOr<std::string> PackFolder(const std::string& dir) {
  nlohmann::json files = nlohmann::json::object();
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    if (!in) return absl::InternalError(absl::StrCat(entry.path().string(), ": cannot read"));
    const std::string text = bytes.str();
    files[entry.path().filename().string()] =
        nlohmann::json::binary_t(std::vector<uint8_t>(text.begin(), text.end()));
  }
  if (ec) return absl::InternalError(absl::StrCat(dir, ": ", ec.message()));
  const std::vector<uint8_t> packed = nlohmann::json::to_cbor(files);
  return std::string(packed.begin(), packed.end());
}

absl::Status UnpackFolder(const std::string& blob, const std::string& dir) {
  const nlohmann::json files = nlohmann::json::from_cbor(blob, /*strict=*/true,
                                                         /*allow_exceptions=*/false);
  if (files.is_discarded() || !files.is_object()) {
    return absl::InvalidArgumentError("rank 0's agent: a damaged blob");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return absl::InternalError(absl::StrCat(dir, ": ", ec.message()));
  for (const auto& [name, bytes] : files.items()) {
    if (!bytes.is_binary() || name.empty() || absl::StrContains(name, "/") || name == "..") {
      return absl::InvalidArgumentError(absl::StrCat("rank 0's agent: a damaged entry ", name));
    }
    std::ofstream out(fs::path(dir) / name, std::ios::binary);
    const auto& b = bytes.get_binary();
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    if (!out) return absl::InternalError(absl::StrCat(dir, "/", name, ": cannot write"));
  }
  return absl::OkStatus();
}

std::string EncodeEnded(const std::vector<EndedEpisode>& episodes) {
  nlohmann::json all = nlohmann::json::array();
  for (const auto& e : episodes) {
    all.push_back({e.level, e.captured, e.reward_per_step, e.row_tail});
  }
  return all.dump();
}

absl::StatusOr<std::vector<EndedEpisode>> DecodeEnded(const std::string& text) {
  const nlohmann::json all = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (all.is_discarded() || !all.is_array()) {
    return absl::InvalidArgumentError("a rank's ended episodes: not a JSON array");
  }
  std::vector<EndedEpisode> episodes;
  for (const auto& e : all) {
    // A reward of NaN is written as null.
    if (!e.is_array() || e.size() != 4 || !e[0].is_number_integer() || !e[1].is_boolean() ||
        !(e[2].is_number() || e[2].is_null()) || !e[3].is_string()) {
      return absl::InvalidArgumentError("a rank's ended episodes: a damaged entry");
    }
    episodes.push_back({e[0].get<int>(), e[1].get<bool>(),
                        e[2].is_null() ? std::nan("") : e[2].get<double>(),
                        e[3].get<std::string>()});
  }
  return episodes;
}

int64_t MaxSeedEpisode(const std::string& path, int64_t max_rows) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return -1;
  int column = -1, at = 0;
  for (absl::string_view name : absl::StrSplit(line, ',')) {
    if (name == "seed_episode") column = at;
    ++at;
  }
  int64_t newest = -1;
  for (int64_t row = 0; column >= 0 && row < max_rows && std::getline(in, line); ++row) {
    const std::vector<absl::string_view> cells = absl::StrSplit(line, ',');
    int64_t seed = 0;
    if (column < static_cast<int>(cells.size()) && absl::SimpleAtoi(cells[column], &seed)) {
      newest = std::max(newest, seed);
    }
  }
  return newest;
}

bool CsvHasRankColumn(const std::string& path) {
  std::ifstream in(path);
  std::string header;
  if (!std::getline(in, header)) return false;
  return absl::EndsWith(header, ",rank");
}

}  // namespace auvhunt::learner
