// RunSpec's one JSON mapping: each section's fields are listed once, in a
// Visit function that both the writer and the reader walk.
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/json_difference.h"
#include "nlohmann/json.hpp"
#include "runs/run_spec.h"
#include "sim/env_spec_json.h"
#include "sim/policy_names.h"

namespace auvhunt::runs {
namespace {

using Json = nlohmann::ordered_json;

template <typename V>
void VisitSac(learner::SacConfig& c, V& v) {
  v("hidden", c.hidden);
  v("actor_lr", c.actor_lr);
  v("critic_lr", c.critic_lr);
  v("alpha_lr", c.alpha_lr);
  v("gamma", c.gamma);
  v("tau", c.tau);
  v("batch_size", c.batch_size);
  v("initial_alpha", c.initial_alpha);
  v("target_entropy", c.target_entropy);
  v("layout", c.layout);
  v("critic", c.critic);
  v("critic_layer_norm", c.critic_layer_norm);
  v("entropy_backup", c.entropy_backup);
  v("zero_actor_head", c.zero_actor_head);
}

template <typename V>
void VisitMaddpg(learner::MaddpgConfig& c, V& v) {
  v("noise_start", c.noise_start);
  v("noise_end", c.noise_end);
  v("noise_decay_transitions", c.noise_decay_transitions);
  v("grad_clip", c.grad_clip);
  v("action_l2", c.action_l2);
}

template <typename V>
void VisitMappo(learner::MappoConfig& c, V& v) {
  v("env_steps", c.env_steps);
  v("rollout_steps", c.rollout_steps);
  v("epochs", c.epochs);
  v("minibatches", c.minibatches);
  v("clip", c.clip);
  v("lr", c.lr);
  v("adam_eps", c.adam_eps);
  v("entropy_coef", c.entropy_coef);
  v("value_coef", c.value_coef);
  v("huber_delta", c.huber_delta);
  v("max_grad_norm", c.max_grad_norm);
  v("gamma", c.gamma);
  v("lambda", c.lambda);
  v("hidden", c.hidden);
  v("initial_log_std", c.initial_log_std);
  v("value_norm", c.value_norm);
  v("eval_every_steps", c.eval_every_steps);
  v("checkpoint_every_steps", c.checkpoint_every_steps);
}

template <typename V>
void VisitStack(StackSpec& s, V& v) {
  v("predictor", s.predictor);
  v("residual_base", s.residual_base);
  v("residual_scale", s.residual_scale);
  v("guide", s.guide);
  v("guide_steps", s.guide_steps);
  v("guide_drop", s.guide_drop);
  v("guide_window", s.guide_window);
  v("guide_drop_success", s.guide_drop_success);
  v("dagger_expert", s.dagger_expert);
  v("dagger_squared_error", s.dagger_squared_error);
  v("dagger_sac", s.dagger_sac);
  v("demos", s.demos);
  v("demo_fraction", s.demo_fraction);
  v("pretrain_actor_steps", s.pretrain_actor_steps);
  v("pretrain_critic_steps", s.pretrain_critic_steps);
  v("bc_weight", s.bc_weight);
  v("bc_anneal_episodes", s.bc_anneal_episodes);
  v("record_demos_with", s.record_demos_with);
  v("record_demos_episodes", s.record_demos_episodes);
  v("actor_input_norm", s.actor_input_norm);
}

// The learner's own numbers (its algorithm and sections apart).
template <typename V>
void VisitLearner(LearnerSpec& l, V& v) {
  v("preset", l.preset);
  v("seed", l.seed);
  v("episodes", l.episodes);
  v("warmup_steps", l.warmup_steps);
  v("updates_per_step", l.updates_per_step);
  v("replay_capacity", l.replay_capacity);
  v("eval_every", l.eval_every);
  v("eval_episodes", l.eval_episodes);
  v("checkpoint_every", l.checkpoint_every);
  v("keep_checkpoints", l.keep_checkpoints);
  v("max_wall_s", l.max_wall_s);
}

// Which sections a learner reads.
bool ReadsSac(learner::Algorithm a) { return learner::LearnerOf(a) != learner::Learner::kMappo; }
bool ReadsMaddpg(learner::Algorithm a) {
  return learner::LearnerOf(a) == learner::Learner::kMaddpg;
}
bool ReadsMappo(learner::Algorithm a) { return learner::LearnerOf(a) == learner::Learner::kMappo; }

// Writes each visited field into an object.
struct Writer {
  Json* out;
  template <typename T>
  void operator()(const char* key, T& value) {
    (*out)[key] = value;
  }
  void operator()(const char* key, learner::NetworkLayout& value) {
    (*out)[key] = learner::NetworkLayoutName(value);
  }
  void operator()(const char* key, learner::CriticInput& value) {
    (*out)[key] = learner::CriticInputName(value);
  }
};

// Reads each visited field that the object holds; the first bad one sets
// `status`, naming `path`.key.
struct Reader {
  const Json& in;
  std::string path;
  absl::Status* status;
  std::set<std::string> known;

  std::string Field(const char* key) const { return absl::StrCat(path, ".", key); }
  void Fail(const char* key, const std::string& why) {
    if (status->ok()) *status = absl::InvalidArgumentError(absl::StrCat(Field(key), ": ", why));
  }
  const Json* Find(const char* key) {
    known.insert(key);
    if (!status->ok()) return nullptr;
    auto it = in.find(key);
    return it == in.end() ? nullptr : &*it;
  }
  template <typename Int>
  void ReadInteger(const char* key, Int& value) {
    const Json* j = Find(key);
    if (j == nullptr) return;
    if (j->is_number_unsigned()) {
      const auto v = j->get<uint64_t>();
      if (v > static_cast<uint64_t>(std::numeric_limits<Int>::max())) {
        return Fail(key, absl::StrCat("out of range, got ", j->dump()));
      }
      value = static_cast<Int>(v);
    } else if (j->is_number_integer()) {
      const auto v = j->get<int64_t>();
      if (v < 0 && !std::numeric_limits<Int>::is_signed) {
        return Fail(key, absl::StrCat("must be >= 0, got ", v));
      }
      if (v < static_cast<int64_t>(std::numeric_limits<Int>::min()) ||
          (v > 0 &&
           static_cast<uint64_t>(v) > static_cast<uint64_t>(std::numeric_limits<Int>::max()))) {
        return Fail(key, absl::StrCat("out of range, got ", v));
      }
      value = static_cast<Int>(v);
    } else {
      Fail(key, absl::StrCat("must be an integer, got ", j->dump()));
    }
  }
  void operator()(const char* key, int& value) { ReadInteger(key, value); }
  void operator()(const char* key, int64_t& value) { ReadInteger(key, value); }
  void operator()(const char* key, uint64_t& value) { ReadInteger(key, value); }
  void operator()(const char* key, double& value) {
    const Json* j = Find(key);
    if (j == nullptr) return;
    if (!j->is_number()) return Fail(key, absl::StrCat("must be a number, got ", j->dump()));
    value = j->get<double>();
  }
  void operator()(const char* key, bool& value) {
    const Json* j = Find(key);
    if (j == nullptr) return;
    if (!j->is_boolean()) return Fail(key, absl::StrCat("must be true or false, got ", j->dump()));
    value = j->get<bool>();
  }
  void operator()(const char* key, std::string& value) {
    const Json* j = Find(key);
    if (j == nullptr) return;
    if (!j->is_string()) return Fail(key, absl::StrCat("must be a string, got ", j->dump()));
    value = j->get<std::string>();
  }
  template <typename Enum>
  void ReadName(const char* key, Enum& value, absl::Status (*parse)(const std::string&, Enum*)) {
    std::string name;
    (*this)(key, name);
    if (name.empty() || !status->ok()) return;
    if (absl::Status s = parse(name, &value); !s.ok()) Fail(key, std::string(s.message()));
  }
  void operator()(const char* key, learner::NetworkLayout& value) {
    ReadName(key, value, &learner::ParseNetworkLayout);
  }
  void operator()(const char* key, learner::CriticInput& value) {
    ReadName(key, value, &learner::ParseCriticInput);
  }
  // After the visit: a key the section does not have.
  void RefuseUnknownKeys() {
    if (!status->ok()) return;
    for (const auto& [key, value] : in.items()) {
      if (known.count(key) == 0) return Fail(key.c_str(), "unknown key");
    }
  }
};

Json SpecToJsonValue(RunSpec spec) {
  Json j = {{"format", kRunSpecFormat},
            {"scenario", spec.scenario},
            {"backend", spec.backend},
            {"num_envs", spec.num_envs},
            {"episode", Json::parse(sim::EpisodeConfigToJson(spec.episode))}};
  Json stack = Json::object();
  Writer stack_writer{&stack};
  VisitStack(spec.stack, stack_writer);
  j["stack"] = stack;
  LearnerSpec& l = spec.learner;
  Json learner = {{"algorithm", learner::AlgorithmName(l.algorithm)}};
  Writer learner_writer{&learner};
  VisitLearner(l, learner_writer);
  auto section = [&](const char* name, auto visit) {
    Json s = Json::object();
    Writer w{&s};
    visit(w);
    learner[name] = s;
  };
  if (ReadsSac(l.algorithm)) section("sac", [&](Writer& w) { VisitSac(l.sac, w); });
  if (ReadsMaddpg(l.algorithm)) section("maddpg", [&](Writer& w) { VisitMaddpg(l.maddpg, w); });
  if (ReadsMappo(l.algorithm)) section("mappo", [&](Writer& w) { VisitMappo(l.mappo, w); });
  j["learner"] = learner;
  j["curriculum"] =
      spec.curriculum ? Json::parse(learner::CurriculumToJson(*spec.curriculum)) : Json();
  return j;
}

// Reads section `key` of `parent` (an object, when present) by `visit`.
template <typename Visit>
void ReadSection(const Json& parent, const char* key, const std::string& path, absl::Status* status,
                 Visit visit) {
  if (!status->ok() || !parent.contains(key)) return;
  const Json& in = parent.at(key);
  if (!in.is_object()) {
    *status = absl::InvalidArgumentError(absl::StrCat(path, ": must be an object"));
    return;
  }
  Reader reader{in, path, status, {}};
  visit(reader);
  reader.RefuseUnknownKeys();
}

absl::Status ReadLearner(const Json& in, LearnerSpec* l) {
  absl::Status status;
  if (!in.is_object()) return absl::InvalidArgumentError("learner: must be an object");
  Reader reader{in, "learner", &status, {"sac", "maddpg", "mappo"}};
  std::string algorithm = learner::AlgorithmName(l->algorithm);
  reader("algorithm", algorithm);
  if (!status.ok()) return status;
  auto parsed = learner::ParseAlgorithm(algorithm);
  if (!parsed.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("learner.algorithm: ", parsed.status().message()));
  }
  l->algorithm = *parsed;
  VisitLearner(*l, reader);
  reader.RefuseUnknownKeys();
  const std::pair<const char*, bool> sections[] = {{"sac", ReadsSac(l->algorithm)},
                                                   {"maddpg", ReadsMaddpg(l->algorithm)},
                                                   {"mappo", ReadsMappo(l->algorithm)}};
  for (const auto& [name, read] : sections) {
    if (status.ok() && in.contains(name) && !read) {
      return absl::InvalidArgumentError(
          absl::StrCat("learner.", name, ": not read by ", learner::AlgorithmName(l->algorithm)));
    }
  }
  ReadSection(in, "sac", "learner.sac", &status, [&](Reader& r) { VisitSac(l->sac, r); });
  ReadSection(in, "maddpg", "learner.maddpg", &status,
              [&](Reader& r) { VisitMaddpg(l->maddpg, r); });
  ReadSection(in, "mappo", "learner.mappo", &status, [&](Reader& r) { VisitMappo(l->mappo, r); });
  return status;
}

}  // namespace

std::string RunSpecToJson(const RunSpec& spec) { return SpecToJsonValue(spec).dump(1) + "\n"; }

absl::StatusOr<RunSpec> RunSpecFromJson(const std::string& text) {
  Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return absl::InvalidArgumentError("run_spec: not JSON");
  if (!j.is_object()) return absl::InvalidArgumentError("run_spec: must be a JSON object");
  RunSpec spec;
  absl::Status status;
  Reader top{j, "run_spec", &status, {"episode", "stack", "learner", "curriculum"}};
  std::string format = kRunSpecFormat;
  top("format", format);
  if (status.ok() && format != kRunSpecFormat) {
    return absl::InvalidArgumentError(
        absl::StrCat("format: \"", format, "\" is not \"", kRunSpecFormat, "\""));
  }
  top("scenario", spec.scenario);
  top("backend", spec.backend);
  top("num_envs", spec.num_envs);
  top.RefuseUnknownKeys();
  // The top level's fields are named without a prefix.
  if (!status.ok()) {
    std::string message(status.message());
    if (message.rfind("run_spec.", 0) == 0) message = message.substr(9);
    return absl::InvalidArgumentError(message);
  }
  if (j.contains("episode")) {
    auto episode = sim::EpisodeConfigFromJson(j.at("episode").dump());
    if (!episode.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("episode: ", episode.status().message()));
    }
    spec.episode = *episode;
  }
  ReadSection(j, "stack", "stack", &status, [&](Reader& r) { VisitStack(spec.stack, r); });
  if (!status.ok()) return status;
  // Specs written before the hunters' renames name them by their earlier
  // names: read as today's (sim/policy_names.h), so a resume compares like
  // with like.
  for (std::string* name :
       {&spec.stack.residual_base, &spec.stack.guide, &spec.stack.dagger_expert}) {
    *name = sim::CanonicalPolicyName(*name);
  }
  if (j.contains("learner")) {
    if (absl::Status s = ReadLearner(j.at("learner"), &spec.learner); !s.ok()) return s;
  }
  if (j.contains("curriculum") && !j.at("curriculum").is_null()) {
    const Json& c = j.at("curriculum");
    const std::string name = c.is_object() ? c.value("name", std::string("curriculum")) : "";
    Json ladder = c;
    if (ladder.is_object()) ladder.erase("name");
    auto parsed = learner::ParseCurriculum(ladder.dump(), "curriculum");
    if (!parsed.ok()) return parsed.status();
    parsed->name = name;
    spec.curriculum = *parsed;
  }
  return spec;
}

std::string RunSpecDifference(const RunSpec& there, const RunSpec& here,
                              const std::vector<std::string>& ignored) {
  return JsonDifference(SpecToJsonValue(there), SpecToJsonValue(here), "", ignored);
}

}  // namespace auvhunt::runs
