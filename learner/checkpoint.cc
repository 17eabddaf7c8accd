#include "learner/checkpoint.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/atomic_file.h"
#include "common/status_macros.h"
#include "learner/exported_actor.h"
#include "nlohmann/json.hpp"
#include "sim/env_spec_json.h"
#include "sim/policy_names.h"

namespace auvhunt::learner {
namespace fs = std::filesystem;
namespace {

// Spec fields a checkpoint's actors and learner do not depend on.
const std::vector<std::string>& LayoutFields() {
  static const std::vector<std::string> kFields = {"max_steps", "volume", "episode.max_steps",
                                                   "episode.jitter"};
  return kFields;
}

// MAPPO's part of DescribeLearner.
void DescribeMappo(const MappoConfig& m, nlohmann::json* out) {
  nlohmann::json& j = *out;
  j["hidden"] = m.hidden;
  j["networks"] = "shared";
  j["mappo"] = {{"rollout_steps", m.rollout_steps},
                {"epochs", m.epochs},
                {"minibatches", m.minibatches},
                {"clip", m.clip},
                {"lr", m.lr},
                {"adam_eps", m.adam_eps},
                {"entropy_coef", m.entropy_coef},
                {"value_coef", m.value_coef},
                {"huber_delta", m.huber_delta},
                {"max_grad_norm", m.max_grad_norm},
                {"gamma", m.gamma},
                {"lambda", m.lambda},
                {"initial_log_std", m.initial_log_std},
                {"value_norm", m.value_norm},
                {"env_steps", m.env_steps}};
}

// The learner's side of the run description (the environment's is the spec).
nlohmann::json DescribeLearner(const TrainConfig& c) {
  nlohmann::json j = {
      {"algorithm", AlgorithmName(c.algorithm)},
      {"learner", LearnerName(LearnerOf(c.algorithm))},
      {"scenario", c.scenario},
      {"predictor", c.predictor},
      {"preset", c.preset},
      {"hidden", c.sac.hidden},
      {"networks", NetworkLayoutName(c.sac.layout)},
      {"critic", CriticInputName(c.sac.critic)},
      {"critic_layer_norm", c.sac.critic_layer_norm},
      {"entropy_backup", c.sac.entropy_backup},
      {"target_entropy", c.sac.target_entropy},
      {"initial_alpha", c.sac.initial_alpha},
      {"batch_size", c.sac.batch_size},
      {"gamma", c.sac.gamma},
      {"tau", c.sac.tau},
      {"lr", c.sac.actor_lr},
      {"critic_lr", c.sac.critic_lr},
      {"warmup_steps", c.warmup_steps},
      {"updates_per_step", c.updates_per_step},
      {"replay_capacity", c.replay_capacity},
      {"guide", c.jump_start.guide ? c.jump_start.guide_name : "none"},
      {"guide_steps", c.jump_start.guide ? c.jump_start.steps : 0},
      {"dagger", c.dagger.expert_name.empty() ? "none" : c.dagger.expert_name},
      {"dagger_loss", c.dagger.squared_error ? "squared" : "likelihood"},
      {"dagger_learner", c.dagger.sac ? "sac" : "imitation"},
      {"actor_input_norm", c.actor_input_norm},
      {"residual", c.residual_base},
      {"residual_scale", c.residual_base.empty() ? 0.0 : c.residual_scale},
      {"demos", c.demos.active() ? c.demos.file : ""},
      {"demo_view", c.demos.active() ? c.demos.view : ""},
      {"demo_rows", c.demos.active() ? c.demos.rows->size() : 0},
      {"demo_fraction", c.demos.active() ? c.demos.fraction : 0.0},
      {"pretrain_actor_steps", c.demos.active() ? c.demos.pretrain_actor_steps : 0},
      {"pretrain_critic_steps", c.demos.active() ? c.demos.pretrain_critic_steps : 0},
      {"bc_weight", c.demos.active() || c.dagger.sac ? c.demos.bc_weight : 0.0},
      {"bc_anneal_episodes", c.demos.active() || c.dagger.sac ? c.demos.bc_anneal_episodes : 0},
      {"seed", c.seed},
      {"episode_seed_base", c.episode_seed_base}};
  if (c.curriculum != nullptr) {
    j["curriculum"] = nlohmann::json::parse(CurriculumToJson(*c.curriculum));
  }
  switch (LearnerOf(c.algorithm)) {
    case Learner::kSac:
      break;
    case Learner::kMappo:
      DescribeMappo(c.mappo, &j);
      break;
    case Learner::kMaddpg:
      j["noise_start"] = c.maddpg.noise_start;
      j["noise_end"] = c.maddpg.noise_end;
      j["noise_decay_transitions"] = c.maddpg.noise_decay_transitions;
      j["grad_clip"] = c.maddpg.grad_clip;
      j["action_l2"] = c.maddpg.action_l2;
      break;
  }
  return j;
}

ActorInfo DescribeActors(const TrainConfig& config, const sim::EnvSpec& spec,
                         const TeamAgent& agent) {
  ActorInfo info;
  info.algorithm = AlgorithmName(config.algorithm);
  info.scenario = config.scenario;
  info.num_hunters = spec.num_hunters;
  info.obs_dim = spec.observation_size();
  const bool mappo = IsOnPolicy(config.algorithm);
  info.hidden = mappo ? config.mappo.hidden : config.sac.hidden;
  info.outputs = agent.actor_outputs();
  info.members = mappo || config.sac.layout == NetworkLayout::kShared ? 1 : spec.num_hunters;
  for (const auto& f : spec.observation) info.observation_names.push_back(f.name);
  info.predictor = config.predictor;
  info.episode = spec.episode;
  info.spec = spec;
  info.residual_base = config.residual_base;
  info.residual_scale = config.residual_base.empty() ? 0.0 : config.residual_scale;
  info.run_spec_json = config.run_spec_json;
  return info;
}

absl::StatusOr<nlohmann::json> ReadState(const std::string& ckpt) {
  std::ifstream in(ckpt + "/state.json");
  if (!in) return absl::NotFoundError(absl::StrCat(ckpt, ": no state.json"));
  try {
    nlohmann::json j;
    in >> j;
    return j;
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(ckpt, "/state.json: ", e.what()));
  }
}

// Keeps the newest `keep` checkpoint folders of run `run_id` under `root`.
void Prune(const fs::path& root, int keep, const std::string& run_id) {
  std::error_code ec;
  std::vector<fs::path> all;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("ckpt-", 0) != 0 || n.find(".tmp") != std::string::npos) continue;
    auto state = ReadState(e.path().string());
    if (state.ok() && state->value("run_id", std::string()) == run_id) all.push_back(e.path());
  }
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i + keep < all.size(); ++i) fs::remove_all(all[i], ec);
}

// The first difference between the learner's description in `saved` and
// `now`, over the keys a checkpoint cannot be resumed across.
absl::Status CompareLearner(nlohmann::json saved, const nlohmann::json& now) {
  // Checkpoints from before the predictor slot had none: the stale view.
  if (!saved.contains("predictor")) saved["predictor"] = "hold";
  if (!saved.contains("critic_layer_norm")) saved["critic_layer_norm"] = false;
  if (!saved.contains("dagger")) saved["dagger"] = "none";
  // Checkpoints from before the hunters' renames name the expert by its
  // earlier name (sim/policy_names.h); `now` names it by today's.
  if (saved["dagger"].is_string()) {
    saved["dagger"] = sim::CanonicalPolicyName(saved["dagger"].get<std::string>());
  }
  if (!saved.contains("dagger_learner")) saved["dagger_learner"] = "imitation";
  if (!saved.contains("learner")) saved["learner"] = "sac";
  for (const char* key : {"learner", "predictor", "hidden", "networks", "critic",
                          "critic_layer_norm", "replay_capacity", "dagger", "dagger_learner"}) {
    if (saved.value(key, nlohmann::json()) != now.value(key, nlohmann::json())) {
      return absl::InvalidArgumentError(
          absl::StrCat("checkpoint: ", key, " is ", saved.value(key, nlohmann::json()).dump(),
                       " there but ", now.value(key, nlohmann::json()).dump(), " here"));
    }
  }
  return absl::OkStatus();
}

// Checkpoints from before the spec was recorded: their channel, reward and
// observation fields against the spec (a lossless channel where absent).
absl::Status CompareLegacyFields(const nlohmann::json& saved, const sim::EnvSpec& spec) {
  std::vector<std::string> names;
  for (const auto& f : spec.observation) names.push_back(f.name);
  const sim::DelayConfig& d = spec.episode.delay;
  const nlohmann::json now = {{"num_hunters", spec.num_hunters},
                              {"observation", names},
                              {"latency", d.latency},
                              {"update_period", d.update_period},
                              {"loss_probability", d.loss_probability},
                              {"extra_latency_max", d.extra_latency_max},
                              {"reward", sim::RewardPresetName(spec.episode.reward)}};
  for (const auto& [key, value] : now.items()) {
    nlohmann::json there = saved.value(key, nlohmann::json());
    if (there.is_null() && key == "loss_probability") there = 0.0;
    if (there.is_null() && key == "extra_latency_max") there = 0;
    if (there != value) {
      return absl::InvalidArgumentError(absl::StrCat("checkpoint: ", key, " is ", there.dump(),
                                                     " there but ", value.dump(), " here"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

namespace {

// A checkpoint's state.json: the learner, the spec and the counters.
nlohmann::json DescribeState(const TrainConfig& config, const sim::EnvSpec& spec,
                             const TeamAgent& agent, const CheckpointCounters& counters) {
  nlohmann::json state = DescribeLearner(config);
  state["env_spec"] = nlohmann::json::parse(sim::SpecToJson(spec));
  state["episodes"] = counters.episodes;
  state["env_steps"] = counters.env_steps;
  state["next_episode"] = counters.next_episode;
  state["first_success"] = counters.first_success;
  state["updates_due"] = counters.updates_due;
  state["updates"] = agent.num_updates();
  state["wall_s"] = counters.wall_s;
  state["rng"] = counters.rng;
  state["guide_handover"] = counters.guide_handover;
  state["guide_window"] = counters.guide_window;
  state["run_id"] = counters.run_id;
  if (!config.run_spec_json.empty())
    state["run_spec"] = nlohmann::json::parse(config.run_spec_json);
  if (!counters.curriculum.empty()) {
    state["curriculum_state"] = nlohmann::json::parse(counters.curriculum);
  }
  return state;
}

}  // namespace

absl::Status WriteActorsFolder(const TrainConfig& config, const sim::EnvSpec& spec,
                               const TeamAgent& agent, const CheckpointCounters& counters,
                               const std::string& name, const nlohmann::json& extra) {
  const fs::path final_dir = fs::path(config.out_dir) / name;
  const fs::path tmp = fs::path(config.out_dir) / (name + ".tmp");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) return absl::InternalError(absl::StrCat(tmp.string(), ": ", ec.message()));
  RETURN_IF_ERROR(agent.ExportActors((tmp / "actors.bin").string()));
  RETURN_IF_ERROR(WriteActorInfo(tmp.string(), DescribeActors(config, spec, agent)));
  nlohmann::json state = DescribeState(config, spec, agent, counters);
  state.update(extra);
  RETURN_IF_ERROR(WriteFileAtomically((tmp / "state.json").string(), state.dump(2) + "\n"));
  fs::remove_all(final_dir, ec);
  fs::rename(tmp, final_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat(final_dir.string(), ": ", ec.message()));
  return absl::OkStatus();
}

absl::Status WriteBestActors(const TrainConfig& config, const sim::EnvSpec& spec,
                             const TeamAgent& agent, const CheckpointCounters& counters,
                             double milestone_success) {
  return WriteActorsFolder(config, spec, agent, counters, "best",
                           {{"milestone_success", milestone_success}});
}

double BestMilestoneSuccess(const std::string& out_dir) {
  auto state = ReadState((fs::path(out_dir) / "best").string());
  if (!state.ok()) return -1.0;
  return state->value("milestone_success", -1.0);
}

BestLevelWindow ReadBestLevelWindow(const std::string& out_dir) {
  auto state = ReadState((fs::path(out_dir) / "best-level").string());
  if (!state.ok()) return {};
  return {state->value("curriculum_level", -1), state->value("level_window_successes", 0)};
}

absl::Status WriteCheckpoint(const TrainConfig& config, const sim::EnvSpec& spec,
                             const TeamAgent& agent, const ReplayBuffer& buffer,
                             const CheckpointCounters& counters) {
  const fs::path root = fs::path(config.out_dir) / "checkpoints";
  const std::string name = absl::StrFormat("ckpt-%06d", counters.episodes);
  const fs::path tmp = root / (name + ".tmp");
  const fs::path final_dir = root / name;
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) return absl::InternalError(absl::StrCat(tmp.string(), ": ", ec.message()));
  RETURN_IF_ERROR(agent.Save(tmp.string()));
  RETURN_IF_ERROR(buffer.Save((tmp / "replay.bin").string()));
  RETURN_IF_ERROR(agent.ExportActors((tmp / "actors.bin").string()));
  if (config.group_predictor != nullptr) {
    RETURN_IF_ERROR(config.group_predictor->Save(tmp.string()));
  }
  RETURN_IF_ERROR(WriteActorInfo(tmp.string(), DescribeActors(config, spec, agent)));
  const nlohmann::json state = DescribeState(config, spec, agent, counters);
  RETURN_IF_ERROR(WriteFileAtomically((tmp / "state.json").string(), state.dump(2) + "\n"));
  fs::remove_all(final_dir, ec);
  fs::rename(tmp, final_dir, ec);
  if (ec) return absl::InternalError(absl::StrCat(final_dir.string(), ": ", ec.message()));
  RETURN_IF_ERROR(WriteFileAtomically((fs::path(config.out_dir) / "latest").string(), name + "\n"));
  Prune(root, config.keep_checkpoints, counters.run_id);
  return absl::OkStatus();
}

absl::Status CheckSameDemos(const std::string& checkpoint, const TrainConfig& config) {
  ASSIGN_OR_RETURN(nlohmann::json saved, ReadState(checkpoint));
  const nlohmann::json now = DescribeLearner(config);
  for (const char* key : {"demo_rows", "demo_view"}) {
    const nlohmann::json there = saved.value(key, now.value(key, nlohmann::json()));
    if (there != now.value(key, nlohmann::json())) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--demos: the checkpoint was trained with ", saved.value("demo_rows", 0), " demo rows (",
          saved.value("demos", std::string()), ", view ", saved.value("demo_view", std::string()),
          "), this run has ", now.value("demo_rows", 0), "; resume with the same --demos file"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckSameSetup(const std::string& checkpoint, const TrainConfig& config,
                            const sim::EnvSpec& spec) {
  ASSIGN_OR_RETURN(nlohmann::json saved, ReadState(checkpoint));
  RETURN_IF_ERROR(CompareLearner(saved, DescribeLearner(config)));
  if (!saved.contains("env_spec")) return CompareLegacyFields(saved, spec);
  ASSIGN_OR_RETURN(sim::EnvSpec there, sim::SpecFromJson(saved["env_spec"].dump()));
  const std::string difference = sim::SpecDifference(there, spec, LayoutFields());
  if (!difference.empty()) return absl::InvalidArgumentError("checkpoint: " + difference);
  return absl::OkStatus();
}

absl::StatusOr<CheckpointCounters> ReadCounters(const std::string& checkpoint) {
  ASSIGN_OR_RETURN(nlohmann::json state, ReadState(checkpoint));
  CheckpointCounters c;
  c.episodes = state.value("episodes", 0);
  c.env_steps = state.value("env_steps", int64_t{0});
  c.next_episode = state.value("next_episode", int64_t{0});
  c.first_success = state.value("first_success", -1);
  c.updates_due = state.value("updates_due", 0.0);
  c.wall_s = state.value("wall_s", 0.0);
  c.rng = state.value("rng", std::string());
  c.guide_handover = state.value("guide_handover", -1);
  c.guide_window = state.value("guide_window", std::string());
  c.run_id = state.value("run_id", std::string());
  if (state.contains("curriculum_state")) c.curriculum = state["curriculum_state"].dump();
  return c;
}

absl::StatusOr<TrainConfig> ReadTrainConfig(const std::string& checkpoint) {
  ASSIGN_OR_RETURN(nlohmann::json j, ReadState(checkpoint));
  TrainConfig c;
  {
    auto algorithm = ParseAlgorithm(j.value("algorithm", std::string("sac")));
    if (!algorithm.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(checkpoint, ": algorithm: ", algorithm.status().message()));
    }
    c.algorithm = *algorithm;
  }
  c.scenario = j.value("scenario", c.scenario);
  c.predictor = j.value("predictor", c.predictor);
  c.sac.hidden = j.value("hidden", 256);
  c.sac.batch_size = j.value("batch_size", 256);
  c.updates_per_step = j.value("updates_per_step", 0.25);
  c.replay_capacity = j.value("replay_capacity", 300000);
  RETURN_IF_ERROR(ParseNetworkLayout(j.value("networks", "ensemble"), &c.sac.layout));
  RETURN_IF_ERROR(ParseCriticInput(j.value("critic", "paper"), &c.sac.critic));
  c.sac.critic_layer_norm = j.value("critic_layer_norm", false);
  c.sac.entropy_backup = j.value("entropy_backup", true);
  c.sac.target_entropy = j.value("target_entropy", c.sac.target_entropy);
  c.sac.initial_alpha = j.value("initial_alpha", c.sac.initial_alpha);
  if (LearnerOf(c.algorithm) == Learner::kMaddpg) {
    c.sac.actor_lr = j.value("lr", c.sac.actor_lr);
    c.sac.critic_lr = j.value("critic_lr", c.sac.critic_lr);
    c.sac.gamma = j.value("gamma", c.sac.gamma);
    c.sac.tau = j.value("tau", c.sac.tau);
    c.maddpg.noise_start = j.value("noise_start", c.maddpg.noise_start);
    c.maddpg.noise_end = j.value("noise_end", c.maddpg.noise_end);
    c.maddpg.noise_decay_transitions =
        j.value("noise_decay_transitions", c.maddpg.noise_decay_transitions);
    c.maddpg.grad_clip = j.value("grad_clip", c.maddpg.grad_clip);
    c.maddpg.action_l2 = j.value("action_l2", c.maddpg.action_l2);
  }
  if (IsOnPolicy(c.algorithm) && j.contains("mappo")) {
    // Fine-tuning keeps the run's PPO settings.
    const nlohmann::json& m = j["mappo"];
    MappoConfig& p = c.mappo;
    p.hidden = c.sac.hidden;
    p.rollout_steps = m.value("rollout_steps", p.rollout_steps);
    p.epochs = m.value("epochs", p.epochs);
    p.minibatches = m.value("minibatches", p.minibatches);
    p.clip = m.value("clip", p.clip);
    p.lr = m.value("lr", p.lr);
    p.adam_eps = m.value("adam_eps", p.adam_eps);
    p.entropy_coef = m.value("entropy_coef", p.entropy_coef);
    p.value_coef = m.value("value_coef", p.value_coef);
    p.huber_delta = m.value("huber_delta", p.huber_delta);
    p.max_grad_norm = m.value("max_grad_norm", p.max_grad_norm);
    p.gamma = m.value("gamma", p.gamma);
    p.lambda = m.value("lambda", p.lambda);
    p.initial_log_std = m.value("initial_log_std", p.initial_log_std);
    p.value_norm = m.value("value_norm", p.value_norm);
    c.sac.layout = NetworkLayout::kShared;
  }
  // A DAgger run's expert, by name: fine-tuning builds it again to label the
  // test episodes (learner/trainer.h, Finetune).
  const std::string dagger = j.value("dagger", "none");
  if (dagger != "none") c.dagger.expert_name = dagger;
  c.dagger.squared_error = j.value("dagger_loss", "squared") == "squared";
  c.dagger.sac = j.value("dagger_learner", "imitation") == "sac";
  return c;
}

absl::StatusOr<sim::EnvSpec> ReadCheckpointSpec(const std::string& checkpoint) {
  ASSIGN_OR_RETURN(nlohmann::json state, ReadState(checkpoint));
  if (!state.contains("env_spec")) {
    return absl::NotFoundError(absl::StrCat(checkpoint, "/state.json: no env_spec"));
  }
  return sim::SpecFromJson(state["env_spec"].dump());
}

absl::StatusOr<std::string> LatestCheckpoint(const std::string& path) {
  std::error_code ec;
  if (fs::exists(fs::path(path) / "state.json", ec)) return path;
  std::ifstream in(fs::path(path) / "latest");
  std::string name;
  if (!in || !std::getline(in, name) || name.empty()) {
    return absl::NotFoundError(absl::StrCat(path, ": no checkpoint (no 'latest' file)"));
  }
  const fs::path dir = fs::path(path) / "checkpoints" / name;
  if (!fs::exists(dir / "state.json", ec)) {
    return absl::NotFoundError(absl::StrCat(dir.string(), ": checkpoint is missing"));
  }
  return dir.string();
}

std::string NewRunId() {
  std::random_device device;
  const uint64_t id = (static_cast<uint64_t>(device()) << 32) ^ device();
  return absl::StrFormat("%016x", id);
}

std::string CheckpointRunSpec(const std::string& run_dir) {
  auto latest = LatestCheckpoint(run_dir);
  if (!latest.ok()) return "";
  auto state = ReadState(*latest);
  if (!state.ok() || !state->contains("run_spec")) return "";
  return (*state)["run_spec"].dump();
}

absl::StatusOr<uint64_t> CheckpointEpisodeSeedBase(const std::string& run_dir, uint64_t seed) {
  ASSIGN_OR_RETURN(std::string ckpt, LatestCheckpoint(run_dir));
  ASSIGN_OR_RETURN(nlohmann::json state, ReadState(ckpt));
  if (!state.contains("episode_seed_base")) return seed * 1000003;  // the rule before it was kept
  return state["episode_seed_base"].get<uint64_t>();
}

absl::StatusOr<int64_t> CheckpointNextEpisode(const std::string& run_dir) {
  ASSIGN_OR_RETURN(std::string ckpt, LatestCheckpoint(run_dir));
  ASSIGN_OR_RETURN(CheckpointCounters counters, ReadCounters(ckpt));
  return counters.next_episode;
}

}  // namespace auvhunt::learner
