#include "learner/demo_render.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "learner/predicting_env.h"

namespace auvhunt::learner {
namespace {

// A BatchedEnv of one env that replays stored episodes one after the other,
// whatever the actions: what the world reported when they were recorded.
class DemoReplayEnv : public sim::BatchedEnv {
 public:
  explicit DemoReplayEnv(const DemoSet& demos) : demos_(demos), spec_(demos.header.spec) {}

  const sim::EnvSpec& spec() const override { return spec_; }
  int num_envs() const override { return 1; }
  absl::Status Reset(sim::BatchStep* out) override {
    episode_ = 0;
    t_ = 0;
    Fill(out);
    return absl::OkStatus();
  }
  absl::Status ResetEnvs(const std::vector<int>&, sim::BatchStep*) override {
    return absl::UnimplementedError("demo replay: ResetEnvs is not supported");
  }
  absl::Status Step(const std::vector<float>&, sim::BatchStep* out) override {
    if (episode_ >= static_cast<int>(demos_.episodes.size())) {
      return absl::OutOfRangeError("demo replay: no episodes left");
    }
    const DemoEpisode& e = demos_.episodes[episode_];
    const int h = spec_.num_hunters;
    const int steps = e.steps(h);
    ++t_;
    const bool ended = t_ == steps;
    out->reward.assign(e.reward.begin() + (t_ - 1) * h, e.reward.begin() + t_ * h);
    out->reward_terms.assign(static_cast<size_t>(h) * sim::kNumRewardTerms, 0.0f);
    out->terminated = {static_cast<uint8_t>(ended && e.terminated)};
    out->truncated = {static_cast<uint8_t>(ended && e.truncated)};
    out->outcome = {ended ? e.outcome : sim::Outcome::kNone};
    out->ended.clear();
    if (ended) {
      Slice(e, t_, &out->final_observation, &out->final_global_state, &out->final_information_age);
      sim::EpisodeSummary summary;
      summary.episode = episode_;
      summary.outcome = e.outcome;
      summary.steps = steps;
      out->ended.push_back(summary);
      ++episode_;
      t_ = 0;
    }
    if (episode_ < static_cast<int>(demos_.episodes.size())) {
      const DemoEpisode& now = demos_.episodes[episode_];
      Slice(now, t_, &out->observation, &out->global_state, &out->information_age);
    }
    if (!ended) {  // final_* are read only where an episode ended, but must be sized
      out->final_observation = out->observation;
      out->final_global_state = out->global_state;
      out->final_information_age = out->information_age;
    }
    out->episode = {episode_};
    return absl::OkStatus();
  }

 private:
  // Episode `e`'s observation, global state and ages at step t.
  void Slice(const DemoEpisode& e, int t, std::vector<float>* obs, std::vector<float>* global,
             std::vector<float>* ages) const {
    const size_t hd = static_cast<size_t>(spec_.num_hunters) * spec_.observation_size();
    const size_t g = spec_.global_state_size();
    const size_t links = static_cast<size_t>(spec_.num_hunters) * (spec_.num_hunters - 1);
    obs->assign(e.observation.begin() + t * hd, e.observation.begin() + (t + 1) * hd);
    global->assign(e.global_state.begin() + t * g, e.global_state.begin() + (t + 1) * g);
    ages->assign(e.information_age.begin() + t * links,
                 e.information_age.begin() + (t + 1) * links);
  }
  void Fill(sim::BatchStep* out) const {
    const int h = spec_.num_hunters;
    out->reward.assign(h, 0.0f);
    out->reward_terms.assign(static_cast<size_t>(h) * sim::kNumRewardTerms, 0.0f);
    out->terminated = {0};
    out->truncated = {0};
    out->outcome = {sim::Outcome::kNone};
    out->ended.clear();
    out->episode = {episode_};
    Slice(demos_.episodes[episode_], t_, &out->observation, &out->global_state,
          &out->information_age);
    out->final_observation = out->observation;
    out->final_global_state = out->global_state;
    out->final_information_age = out->information_age;
  }

  const DemoSet& demos_;
  sim::EnvSpec spec_;
  int episode_ = 0, t_ = 0;
};

}  // namespace

absl::StatusOr<RenderedDemos> RenderDemos(const DemoSet& demos, const std::string& predictor,
                                          std::shared_ptr<GroupPredictor> frozen) {
  if (demos.episodes.empty()) return absl::InvalidArgumentError("demos: the file has no episodes");
  const sim::EnvSpec& spec = demos.header.spec;
  RenderedDemos out;
  out.view = predictor;
  DemoReplayEnv replay(demos);
  sim::BatchedEnv* env = &replay;
  std::unique_ptr<PredictingEnv> slot;
  const bool learned = PredictingEnv::IsLearned(predictor);
  if (learned && frozen == nullptr) out.view = "hold";
  if (out.view != "hold") {
    GroupPredictorUse use;
    use.model = learned ? frozen : nullptr;
    use.learn = false;
    ASSIGN_OR_RETURN(slot, PredictingEnv::Create(&replay, predictor, use));
    env = slot.get();
  }
  const int64_t rows = demos.rows();
  out.rows =
      std::make_shared<ReplayBuffer>(static_cast<int>(std::max<int64_t>(rows, 1)), spec.num_hunters,
                                     spec.observation_size(), spec.global_state_size());
  sim::BatchStep step, next;
  RETURN_IF_ERROR(env->Reset(&step));
  std::vector<float> actions;
  const size_t per_step = static_cast<size_t>(spec.num_hunters) * 3;
  for (const DemoEpisode& e : demos.episodes) {
    const int steps = e.steps(spec.num_hunters);
    for (int t = 0; t < steps; ++t) {
      actions.assign(e.action.begin() + t * per_step, e.action.begin() + (t + 1) * per_step);
      RETURN_IF_ERROR(env->Step(actions, &next));
      out.rows->Add(step, actions, next);
      std::swap(step, next);
    }
    ++out.episodes;
    out.successes += e.outcome == sim::Outcome::kCapture;
  }
  return out;
}

}  // namespace auvhunt::learner
