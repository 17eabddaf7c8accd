#include "learner/exported_actor.h"

#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "common/atomic_file.h"
#include "common/status_macros.h"
#include "nlohmann/json.hpp"
#include "sim/env_spec_json.h"

namespace auvhunt::learner {

absl::Status WriteActorInfo(const std::string& dir, const ActorInfo& info) {
  if (!info.spec) return absl::InvalidArgumentError("actors.json: the spec is required");
  nlohmann::json j = {{"format", kActorsFormatV3},
                      {"algorithm", info.algorithm},
                      {"scenario", info.scenario},
                      {"num_hunters", info.num_hunters},
                      {"obs_dim", info.obs_dim},
                      {"hidden", info.hidden},
                      {"members", info.members},
                      {"outputs", info.outputs},
                      {"predictor", info.predictor},
                      {"env_spec", nlohmann::json::parse(sim::SpecToJson(*info.spec))}};
  if (!info.residual_base.empty()) {
    j["residual"] = {{"base", info.residual_base}, {"scale", info.residual_scale}};
  }
  if (!info.run_spec_json.empty()) j["run_spec"] = nlohmann::json::parse(info.run_spec_json);
  return WriteFileAtomically(dir + "/actors.json", j.dump(2) + "\n");
}

namespace {

// The episode configuration an auvhunt.actors.v1 file describes by fields.
absl::StatusOr<sim::EpisodeConfig> EpisodeFromFields(const nlohmann::json& j) {
  sim::EpisodeConfig e;
  e.delay.latency = j.at("latency").get<int>();
  e.delay.update_period = j.at("update_period").get<int>();
  e.delay.loss_probability = j.value("loss_probability", 0.0);
  e.delay.extra_latency_max = j.value("extra_latency_max", 0);
  e.relative_bearing = j.at("relative_bearing").get<bool>();
  RETURN_IF_ERROR(sim::ParseRewardPreset(j.at("reward").get<std::string>(), &e.reward));
  return e;
}

}  // namespace

absl::StatusOr<ExportedActor> ExportedActor::Load(const std::string& dir) {
  ExportedActor actor;
  const std::string json_path = dir + "/actors.json";
  std::ifstream in(json_path);
  if (!in) return absl::NotFoundError(absl::StrCat(json_path, ": no exported actors here"));
  nlohmann::json j;
  try {
    in >> j;
    ActorInfo& i = actor.info_;
    i.format = j.value("format", std::string(kActorsFormatV1));
    if (i.format != kActorsFormatV1 && i.format != kActorsFormatV2 && i.format != kActorsFormatV3) {
      return absl::InvalidArgumentError(absl::StrCat(json_path, ": format: unknown \"", i.format,
                                                     "\" (", kActorsFormatV1, ", ", kActorsFormatV2,
                                                     ", ", kActorsFormatV3, ")"));
    }
    i.algorithm = j.at("algorithm").get<std::string>();
    i.scenario = j.at("scenario").get<std::string>();
    i.num_hunters = j.at("num_hunters").get<int>();
    i.obs_dim = j.at("obs_dim").get<int>();
    i.hidden = j.at("hidden").get<int>();
    i.members = j.at("members").get<int>();
    i.outputs = j.value("outputs", 6);
    i.predictor = j.value("predictor", std::string("hold"));
    if (j.contains("residual")) {
      i.residual_base = j["residual"].at("base").get<std::string>();
      i.residual_scale = j["residual"].at("scale").get<double>();
    }
    if (j.contains("run_spec")) i.run_spec_json = j["run_spec"].dump();
    if (i.format != kActorsFormatV1) {
      absl::StatusOr<sim::EnvSpec> spec = sim::SpecFromJson(j.at("env_spec").dump());
      if (!spec.ok())
        return absl::InvalidArgumentError(absl::StrCat(json_path, ": ", spec.status().message()));
      i.spec = *std::move(spec);
      i.episode = i.spec->episode;
      for (const auto& f : i.spec->observation) i.observation_names.push_back(f.name);
    } else {
      i.observation_names = j.at("observation").get<std::vector<std::string>>();
      absl::StatusOr<sim::EpisodeConfig> episode = EpisodeFromFields(j);
      if (!episode.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat(json_path, ": ", episode.status().message()));
      }
      i.episode = *episode;
    }
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(json_path, ": ", e.what()));
  }
  const ActorInfo& i = actor.info_;
  if (i.num_hunters < 1 || i.obs_dim < 1 || i.hidden < 1 ||
      (i.members != 1 && i.members != i.num_hunters) || (i.outputs != 3 && i.outputs != 6)) {
    return absl::InvalidArgumentError(absl::StrCat(json_path, ": inconsistent sizes"));
  }
  const std::string bin_path = dir + "/actors.bin";
  std::ifstream bin(bin_path, std::ios::binary);
  if (!bin) return absl::NotFoundError(absl::StrCat(bin_path, ": missing"));
  const int dims[4] = {i.obs_dim, i.hidden, i.hidden, i.outputs};
  for (int l = 0; l < 3; ++l) {
    const int in_dim = dims[l], out_dim = dims[l + 1];
    std::vector<float> w(static_cast<size_t>(i.members) * in_dim * out_dim);
    std::vector<float> b(static_cast<size_t>(i.members) * out_dim);
    bin.read(reinterpret_cast<char*>(w.data()), static_cast<std::streamsize>(w.size() * 4));
    bin.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size() * 4));
    if (!bin) return absl::InvalidArgumentError(absl::StrCat(bin_path, ": truncated"));
    for (int e = 0; e < i.members; ++e) {
      // Stored [in][out] row-major = Eigen column-major [out][in].
      Eigen::Map<const Eigen::MatrixXf> m(w.data() + static_cast<size_t>(e) * in_dim * out_dim,
                                          out_dim, in_dim);
      actor.layers_[l].weight.push_back(m);
      actor.layers_[l].bias.push_back(
          Eigen::Map<const Eigen::VectorXf>(b.data() + static_cast<size_t>(e) * out_dim, out_dim));
    }
  }
  return actor;
}

absl::Status ExportedActor::CheckCompatible(const sim::EnvSpec& spec) const {
  if (spec.num_hunters != info_.num_hunters) {
    return absl::InvalidArgumentError(absl::StrCat("num_hunters: the checkpoint has ",
                                                   info_.num_hunters, ", this scenario ",
                                                   spec.num_hunters));
  }
  if (spec.observation_size() != info_.obs_dim) {
    return absl::InvalidArgumentError(absl::StrCat("observation size: the checkpoint has ",
                                                   info_.obs_dim, ", this environment ",
                                                   spec.observation_size()));
  }
  for (int k = 0; k < info_.obs_dim; ++k) {
    if (spec.observation[k].name != info_.observation_names[k]) {
      return absl::InvalidArgumentError(
          absl::StrCat("observation[", k, "]: the checkpoint has \"", info_.observation_names[k],
                       "\", this environment \"", spec.observation[k].name, "\""));
    }
  }
  return absl::OkStatus();
}

void ExportedActor::Act(const std::vector<float>& obs, int num_envs,
                        std::vector<float>* actions) const {
  const int h = info_.num_hunters, d = info_.obs_dim;
  actions->resize(static_cast<size_t>(num_envs) * h * 3);
  Eigen::VectorXf x(d), y;
  for (int k = 0; k < num_envs; ++k) {
    for (int i = 0; i < h; ++i) {
      const int e = info_.members == 1 ? 0 : i;
      x = Eigen::Map<const Eigen::VectorXf>(obs.data() + (static_cast<size_t>(k) * h + i) * d, d);
      y = (layers_[0].weight[e] * x + layers_[0].bias[e]).cwiseMax(0.0f);
      y = (layers_[1].weight[e] * y + layers_[1].bias[e]).cwiseMax(0.0f);
      y = layers_[2].weight[e] * y + layers_[2].bias[e];
      for (int c = 0; c < 3; ++c)
        (*actions)[(static_cast<size_t>(k) * h + i) * 3 + c] = std::tanh(y[c]);
    }
  }
}

}  // namespace auvhunt::learner
