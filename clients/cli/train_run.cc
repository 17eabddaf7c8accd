#include "clients/cli/train_run.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/cli/demo_recording.h"
#include "clients/cli/env_stack.h"
#include "clients/cli/learning_flags.h"
#include "clients/cli/train_flags.h"
#include "common/status_macros.h"
#include "geometry/scenarios.h"
#include "learner/checkpoint.h"
#include "learner/collective.h"
#include "learner/demo_file.h"
#include "learner/demo_render.h"
#include "learner/group_predictor.h"
#include "learner/group_predictor_factory.h"
#include "learner/group_state.h"
#include "learner/predicting_env.h"
#include "learner/rank_sync.h"
#include "learner/run_folder.h"
#include "learner/train_presets.h"
#include "learner/trainer.h"
#include "nlohmann/json.hpp"

namespace auvhunt::cli {
namespace fs = std::filesystem;
namespace {

// Loads demo file `file`, checks it against `spec` (the training env's,
// naming the first differing field and its flag) and renders it through
// `config->predictor`'s slot into config->demos. Errors name --demos.
absl::Status LoadDemoFile(const std::string& file, const sim::EnvSpec& spec,
                          learner::TrainConfig* c) {
  auto demos = learner::ReadDemos(file);
  if (!demos.ok())
    return absl::Status(demos.status().code(), absl::StrCat("--demos: ", demos.status().message()));
  if (absl::Status s = learner::CheckDemosMatch(*demos, spec); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--demos ", file, ": ", EpisodeFlags::WithFlag(std::string(s.message()))));
  }
  std::shared_ptr<learner::GroupPredictor> frozen;
  if (learner::PredictingEnv::IsLearned(c->predictor) && !demos->header.predictor_from.empty()) {
    learner::GroupPredictorConfig gc;
    gc.kind = c->predictor;
    gc.state_dim = learner::kGroupNumbersPerHunter * spec.num_hunters;
    ASSIGN_OR_RETURN(auto model, learner::MakeGroupPredictor(gc));
    RETURN_IF_ERROR(model->Load(demos->header.predictor_from));
    frozen = std::move(model);
  }
  ASSIGN_OR_RETURN(learner::RenderedDemos rendered,
                   learner::RenderDemos(*demos, c->predictor, frozen));
  c->demos.file = file;
  c->demos.view = rendered.view;
  c->demos.rows = std::move(rendered.rows);
  std::fprintf(stderr,
               "demos: %d episodes of %s (%d captured), %lld transitions, rendered through the "
               "%s view\n",
               rendered.episodes, demos->header.policy.c_str(), rendered.successes,
               static_cast<long long>(c->demos.rows->size()), c->demos.view.c_str());
  return absl::OkStatus();
}

int Fail(const absl::Status& status, bool as_flag) {
  const absl::Status shown = as_flag ? AsTrainFlag(status) : status;
  std::fprintf(stderr, "auvhunt train: %s\n", std::string(shown.message()).c_str());
  return 2;
}

// The learned predictor's model (ssig, mlp) for `hunters` hunters, or null.
absl::StatusOr<std::shared_ptr<learner::GroupPredictor>> MakeGroupModel(
    const std::string& predictor, int hunters, uint64_t seed) {
  if (!learner::PredictingEnv::IsLearned(predictor)) return nullptr;
  learner::GroupPredictorConfig gc;
  gc.kind = predictor;
  gc.state_dim = learner::kGroupNumbersPerHunter * hunters;
  gc.seed = seed;
  ASSIGN_OR_RETURN(auto model, learner::MakeGroupPredictor(gc));
  return std::shared_ptr<learner::GroupPredictor>(std::move(model));
}

// The trainer's configuration of `spec`; what needs the built stack (the
// guide, the expert, the demos' rows, the learned model) comes later.
learner::TrainConfig TrainConfigOf(const runs::RunSpec& spec, const TrainDeployment& d) {
  const runs::StackSpec& s = spec.stack;
  learner::TrainConfig tc;
  runs::ApplyLearnerSpec(spec.learner, &tc);
  tc.predictor = s.predictor;
  tc.residual_base = s.residual_base;
  tc.residual_scale = s.residual_scale;
  tc.jump_start.steps = s.guide_steps;
  tc.jump_start.drop = s.guide_drop;
  tc.jump_start.window = s.guide_window;
  tc.jump_start.drop_success = s.guide_drop_success;
  tc.dagger.squared_error = s.dagger_squared_error;
  tc.dagger.sac = s.dagger_sac;
  tc.demos = runs::DemoSettingsOf(s);
  tc.actor_input_norm = s.actor_input_norm;
  if (spec.curriculum) {
    tc.curriculum = std::make_shared<const learner::CurriculumConfig>(*spec.curriculum);
  }
  tc.out_dir = d.out;
  tc.resume = d.resume;
  tc.progress = !d.quiet;
  return tc;
}

// The training stack of `spec`, whose first layout is `layout`: its
// episodes, their seeds (a resume keeps its own), and the predictor slot
// with its learned model; what `tc` records of them is written there.
absl::StatusOr<StackConfig> TrainStackOf(const runs::RunSpec& spec, const TrainDeployment& d,
                                         const geometry::Layout& layout, learner::TrainConfig* tc) {
  StackConfig sc;
  sc.scenario = spec.scenario;
  sc.server = d.server;
  sc.security = d.security;
  sc.backend = spec.backend;
  sc.batch.num_envs = spec.num_envs;
  sc.batch.seed = learner::TrainingEpisodeSeed(tc->seed);
  if (d.resume) {
    // A resumed run keeps its episodes' seeds (those before the disjoint rule too).
    if (auto base = learner::CheckpointEpisodeSeedBase(d.out, tc->seed); base.ok()) {
      sc.batch.seed = *base;
    }
  }
  tc->episode_seed_base = sc.batch.seed;
  tc->capture = layout.capture;
  sc.batch.global_state = true;
  sc.batch.episode = spec.episode;
  tc->episode = sc.batch.episode;
  if (d.resume) {
    auto next = learner::CheckpointNextEpisode(d.out);
    if (next.ok()) {
      sc.batch.seed += *next;
      sc.batch.layout_offset = *next;
    }
  }
  ASSIGN_OR_RETURN(
      auto model, MakeGroupModel(tc->predictor, static_cast<int>(layout.hunters.size()), tc->seed));
  tc->group_predictor = model;
  sc.predictor = tc->predictor;
  sc.group.model = model;
  sc.learn_predictor = true;
  if (!spec.stack.residual_base.empty()) {
    sc.residual_base = spec.stack.residual_base;
    sc.residual_scale = spec.stack.residual_scale;
  }
  return sc;
}

// The guide, the DAgger expert and the demos: what the spec names, made for
// the built training stack.
absl::Status AttachHelpers(const runs::RunSpec& spec, const EnvStack& train,
                           learner::TrainConfig* tc) {
  const runs::StackSpec& s = spec.stack;
  const sim::BatchedEnv& env = *train.env();
  if (!s.guide.empty()) {
    ASSIGN_OR_RETURN(tc->jump_start.guide,
                     ScriptedByFlag("stack.guide", s.guide, env, train.layout.capture));
    const int max_steps = env.spec().max_steps;
    if (s.guide_steps < 0 || s.guide_steps > max_steps) {
      return absl::InvalidArgumentError(absl::StrCat("stack.guide_steps: must be in [0, ",
                                                     max_steps, "] (the layout's max_steps)"));
    }
    tc->jump_start.guide_name = s.guide;
  }
  if (!s.dagger_expert.empty()) {
    ASSIGN_OR_RETURN(tc->dagger.expert, ScriptedByFlag("stack.dagger_expert", s.dagger_expert, env,
                                                       train.layout.capture));
    tc->dagger.expert_name = s.dagger_expert;
  }
  if (!s.demos.empty()) RETURN_IF_ERROR(LoadDemoFile(s.demos, env.spec(), tc));
  return absl::OkStatus();
}

// The demo file a run records of its teacher into its folder (once: a
// resume finds it there), then loads. --check records nothing.
absl::Status RecordTeacherDemos(const runs::RunSpec& spec, const StackConfig& train_stack,
                                const TrainDeployment& d, const sim::EnvSpec& env_spec,
                                learner::TrainConfig* tc) {
  const std::string file = d.out + "/teacher.demos";
  if (d.check) return absl::OkStatus();
  std::error_code error;
  if (!std::filesystem::exists(file, error)) {
    StackConfig sc = train_stack;
    sc.server.clear();
    sc.predictor = "hold";  // the demos hold the world's view; the slot renders them
    sc.group = learner::GroupPredictorUse();
    sc.learn_predictor = false;
    sc.residual_base.clear();
    DemoRecording r;
    r.policy = spec.stack.record_demos_with;
    r.episodes = spec.stack.record_demos_episodes;
    r.quiet = d.quiet;
    r.command = "train --preset teacher (its own demonstrations)";
    auto demos = RecordDemoSet(sc, r);
    if (!demos.ok()) {
      return absl::Status(demos.status().code(),
                          absl::StrCat("stack.record_demos_with: ", demos.status().message()));
    }
    std::filesystem::create_directories(d.out, error);
    RETURN_IF_ERROR(learner::WriteDemos(file, *demos));
    std::fprintf(stderr, "%s: %zu episodes of %s, %d captured\n", file.c_str(),
                 demos->episodes.size(), r.policy.c_str(), demos->successes());
  }
  return LoadDemoFile(file, env_spec, tc);
}

void PrintTrainResult(const learner::TrainResult& result, const EnvStack& stack,
                      const std::string& predictor) {
  std::printf("episodes            %d%s\n", result.episodes,
              result.finished         ? ""
              : result.stop_requested ? " (stopped by a signal; resume with --resume)"
                                      : " (stopped by --max-minutes; resume with --resume)");
  std::printf("transitions         %lld\n", static_cast<long long>(result.env_steps));
  std::printf("updates             %lld\n", static_cast<long long>(result.updates));
  std::printf("first success       %s\n",
              result.first_success_episode < 0
                  ? "none"
                  : absl::StrFormat("episode %d", result.first_success_episode).c_str());
  std::printf(
      "training success    %.1f %% (95%% CI %.1f–%.1f %%) over this session's %d episodes\n",
      100 * result.success.rate, 100 * result.success.low, 100 * result.success.high,
      result.success.trials);
  std::printf("wall time           %.1f min (all sessions %.1f min)\n", result.wall_s / 60,
              result.total_wall_s / 60);
  if (result.guide_handover >= 0) {
    std::printf("guide handover      step %d at the end\n", result.guide_handover);
  }
  if (stack.predicted == nullptr) return;
  const learner::PredictionStats& ps = stack.predicted->stats();
  std::printf(
      "predictor error     %.2f m (mean collaborator position error the policy saw, "
      "age >= 1, %lld estimates)\n",
      ps.mean_position_error(), static_cast<long long>(ps.position_error_count));
  const auto& model = stack.predicted->model();
  if (model == nullptr) return;
  std::printf(
      "predictor %-9s %lld predictions, %.1f %% accepted, %lld training pairs, %lld "
      "minibatches\n",
      predictor.c_str(), static_cast<long long>(ps.predictions), 100 * ps.acceptance(),
      static_cast<long long>(ps.pairs_added), static_cast<long long>(model->num_train_steps()));
}

// What the learner learns from: "from scratch", "taught by DAgger on
// scripted-v2 (imitation)", "residual on scripted-v2", ...
std::string TaughtBy(const runs::StackSpec& s) {
  std::string by;
  if (!s.dagger_expert.empty()) {
    by = absl::StrCat("taught by DAgger on ", s.dagger_expert,
                      s.dagger_sac ? " (SAC with its labels)" : " (imitation)");
  } else if (!s.residual_base.empty()) {
    by = absl::StrCat("residual on ", s.residual_base);
  } else if (!s.guide.empty()) {
    by = absl::StrCat("jump-started by ", s.guide);
  }
  const std::string demos = !s.demos.empty()               ? s.demos
                            : !s.record_demos_with.empty() ? "its own of " + s.record_demos_with
                                                           : "";
  if (!demos.empty()) absl::StrAppend(&by, by.empty() ? "" : ", ", "cloning demos ", demos);
  return by.empty() ? "from scratch" : by;
}

// The run's first line: what is trained, on what, with which settings.
void PrintTrainHeader(const runs::RunSpec& spec, const learner::TrainConfig& tc,
                      const StackConfig& sc, const std::string& out, int hunters) {
  const std::string taught = TaughtBy(spec.stack);
  if (taught == "from scratch" && hunters >= 6) {
    std::fprintf(stderr,
                 "note: from scratch, the six-hunter task is rarely captured here: the best run "
                 "(MAPPO, ladder capture-k5.json, a lower learning rate at its last rung, one "
                 "seed) captures 25.5 %% frozen on training and 0 %% on unseen layouts, every "
                 "other from-scratch row 0 %% (RESULTS.md); --preset teacher is the recipe that "
                 "captures\n");
  }
  if (tc.predictor == "ssig") {
    std::fprintf(stderr,
                 "note: ssig's predictions replace the stale collaborators only where its "
                 "discriminator accepts them; the last lines give the share accepted\n");
  }
  const sim::DelayConfig& d = sc.batch.episode.delay;
  const std::string channel =
      absl::StrFormat("delay L=%d (loss %g, extra latency 0..%d), predictor %s", d.latency,
                      d.loss_probability, d.extra_latency_max, tc.predictor);
  if (learner::IsOnPolicy(tc.algorithm)) {
    std::fprintf(stderr,
                 "training mappo %s on %s: %lld env-steps in rollouts of %d envs x %d "
                 "steps, %d epochs x %d minibatches, hidden %d, curriculum %s, preset %s, "
                 "reward %s%s, %s -> %s\n",
                 taught.c_str(), tc.scenario.c_str(), static_cast<long long>(tc.mappo.env_steps),
                 spec.num_envs, tc.mappo.rollout_steps, tc.mappo.epochs, tc.mappo.minibatches,
                 tc.mappo.hidden, tc.curriculum ? tc.curriculum->name.c_str() : "none",
                 tc.preset.c_str(), sim::RewardPresetName(sc.batch.episode.reward),
                 sc.batch.episode.team_potential ? " + team potential" : "", channel.c_str(),
                 out.c_str());
    return;
  }
  std::fprintf(stderr,
               "training %s %s on %s: %d episodes, %d envs, preset %s, reward %s, %s, critic "
               "%s, networks %s, hidden %d -> %s\n",
               learner::AlgorithmName(tc.algorithm), taught.c_str(), tc.scenario.c_str(),
               tc.episodes, spec.num_envs, tc.preset.c_str(),
               sim::RewardPresetName(sc.batch.episode.reward), channel.c_str(),
               learner::CriticInputName(tc.sac.critic), learner::NetworkLayoutName(tc.sac.layout),
               tc.sac.hidden, out.c_str());
}

// On a resume: what the run spec changes against the checkpoint's, outside
// its budget and cadence (which a resume may well change), said on stderr.
// The learner's own settings are checked by the trainer (CheckSameSetup).
void NoteSpecChanges(const runs::RunSpec& spec, const std::string& out) {
  const std::string saved = learner::CheckpointRunSpec(out);
  if (saved.empty()) return;
  auto there = runs::RunSpecFromJson(saved);
  if (!there.ok()) return;
  const std::string change = runs::RunSpecDifference(
      *there, spec,
      {"learner.episodes", "learner.max_wall_s", "learner.mappo.env_steps", "learner.eval_every",
       "learner.eval_episodes", "learner.checkpoint_every", "learner.keep_checkpoints",
       "learner.mappo.eval_every_steps", "learner.mappo.checkpoint_every_steps"});
  if (!change.empty()) {
    std::fprintf(stderr, "note: the run spec differs from its checkpoint's: %s\n", change.c_str());
  }
}

// A data-parallel rank's start (docs/distributed.md): the ranks joined,
// rank 0's run spec checked on every rank, and rank 0's episode seeds.
struct RankStart {
  std::unique_ptr<learner::Collective> collective;
  uint64_t seed_base = 0;    // the training episodes' base seed
  int64_t next_episode = 0;  // the first global episode of this session

  // Rank r of W runs the global episodes next + r + W·e
  // (docs/distributed.md#episode-seeds), and trains with the others.
  void Apply(learner::TrainConfig* tc, StackConfig* sc) const {
    const int r = collective->rank();
    tc->episode_seed_base = seed_base;
    sc->batch.seed = seed_base + static_cast<uint64_t>(next_episode + r);
    sc->batch.seed_stride = collective->world_size();
    sc->batch.layout_offset = next_episode + r;
    tc->collective = collective.get();
    tc->first_episode = next_episode;
  }
};

absl::StatusOr<RankStart> JoinRanks(const runs::RunSpec& spec, const TrainDeployment& d) {
  RankStart start;
  ASSIGN_OR_RETURN(start.collective, learner::Collective::Join(d.ranks));
  learner::Collective& c = *start.collective;
  std::string shared;
  if (c.rank() == 0) {
    start.seed_base = learner::TrainingEpisodeSeed(spec.learner.seed);
    if (d.resume) {
      ASSIGN_OR_RETURN(start.seed_base,
                       learner::CheckpointEpisodeSeedBase(d.out, spec.learner.seed));
      // A checkpoint of one process holds its oldest running episode; the
      // ranks start past every episode it began.
      ASSIGN_OR_RETURN(const std::string latest, learner::LatestCheckpoint(d.out));
      ASSIGN_OR_RETURN(const learner::CheckpointCounters counted, learner::ReadCounters(latest));
      start.next_episode = std::max(
          counted.next_episode,
          learner::MaxSeedEpisode((fs::path(d.out) / "metrics.csv").string(), counted.episodes) +
              1);
    }
    shared = nlohmann::json{{"run_spec", runs::RunSpecToJson(spec)},
                            {"seed_base", start.seed_base},
                            {"next_episode", start.next_episode}}
                 .dump();
  }
  RETURN_IF_ERROR(c.Broadcast(&shared));
  const nlohmann::json first = nlohmann::json::parse(shared);
  start.seed_base = first["seed_base"];
  start.next_episode = first["next_episode"];
  std::string mismatch;
  if (c.rank() > 0) {
    auto theirs = runs::RunSpecFromJson(first["run_spec"].get<std::string>());
    if (!theirs.ok()) return theirs.status();
    const std::string difference = runs::RunSpecDifference(*theirs, spec, {});
    if (!difference.empty()) {
      mismatch = absl::StrCat("rank ", c.rank(), " runs another run than rank 0: ", difference);
    }
  }
  ASSIGN_OR_RETURN(const std::vector<std::string> all, c.AllGather(mismatch));
  for (const std::string& m : all) {
    if (!m.empty()) return absl::InvalidArgumentError(m);
  }
  return start;
}

// `train --check`'s line, which the learner service reads the budget from.
void PrintCheckLine(const learner::TrainConfig& tc) {
  const std::string cap =
      tc.max_wall_s > 0 ? absl::StrFormat(", at most %g min", tc.max_wall_s / 60) : "";
  const char* algo = learner::AlgorithmName(tc.algorithm);
  if (learner::IsOnPolicy(tc.algorithm)) {
    std::printf("ok: %s on %s, %lld env-steps%s\n", algo, tc.scenario.c_str(),
                static_cast<long long>(tc.mappo.env_steps), cap.c_str());
  } else {
    std::printf("ok: %s on %s, %d episodes%s\n", algo, tc.scenario.c_str(), tc.episodes,
                cap.c_str());
  }
}

}  // namespace

int TrainFromSpec(const runs::RunSpec& spec, const TrainDeployment& d) {
  // The flags' spec names flags in its errors; a spec file its fields.
  const bool as_flag = d.names_flags;
  if (auto s = spec.Validate(); !s.ok()) return Fail(s, as_flag);
  const bool ranked = d.ranks.world_size > 1 && !d.check;
  RankStart ranks;
  if (ranked) {
    auto joined = JoinRanks(spec, d);
    if (!joined.ok()) return Fail(joined.status(), false);
    ranks = *std::move(joined);
  }
  const bool writer = !ranked || ranks.collective->rank() == 0;
  auto folder = writer ? learner::PrepareRunFolder(d.out, d.resume, d.overwrite, d.check)
                       : absl::StatusOr<learner::RunFolderPlan>(learner::RunFolderPlan{});
  if (!folder.ok()) return Fail(folder.status(), false);
  if (!folder->moved_to.empty()) {
    std::fprintf(stderr, "--overwrite: the run in %s was moved to %s\n", d.out.c_str(),
                 folder->moved_to.c_str());
  }
  auto layouts = geometry::LoadLayoutSet(spec.scenario);
  if (!layouts.ok()) return Fail(layouts.status(), as_flag);
  learner::TrainConfig tc = TrainConfigOf(spec, d);
  tc.run_spec_json = runs::RunSpecToJson(spec);
  if (d.resume && writer) NoteSpecChanges(spec, d.out);
  const geometry::Layout& layout = layouts->front();
  tc.scenario = layouts->size() == 1 ? layout.name : spec.scenario;
  auto sc = TrainStackOf(spec, d, layout, &tc);
  if (!sc.ok()) return Fail(sc.status(), as_flag);
  if (ranked) ranks.Apply(&tc, &*sc);
  if (!spec.stack.residual_base.empty()) tc.sac.zero_actor_head = true;
  auto train = BuildEnvStack(*sc);
  if (!train.ok()) return Fail(train.status(), as_flag);
  if (auto s = AttachHelpers(spec, **train, &tc); !s.ok()) return Fail(s, as_flag);
  if (!spec.stack.record_demos_with.empty()) {
    if (auto s = RecordTeacherDemos(spec, *sc, d, (*train)->env()->spec(), &tc); !s.ok()) {
      return Fail(s, as_flag);
    }
  }
  StackConfig ec = *sc;
  ec.server.clear();
  ec.batch.num_envs = std::min(20, std::max(1, tc.eval_episodes));
  ec.learn_predictor = false;  // evaluations use the model as it is, without feeding it
  ec.batch.layout_offset = 0;
  ec.batch.seed_stride = 1;
  if (auto s = ApplyProtocol("frozen", &ec.batch); !s.ok()) return Fail(s, false);
  auto eval = BuildEnvStack(ec);
  if (!eval.ok()) return Fail(eval.status(), as_flag);
  if (auto s = tc.Validate(); !s.ok()) {
    return Fail(as_flag ? AsTrainFlag(s, /*dash_unknown=*/true) : s, false);
  }
  if (d.check) {
    PrintCheckLine(tc);
    return 0;
  }
  tc.stop_requested = d.stop_requested;
  ReportBlas(d.quiet);
  PrintTrainHeader(spec, tc, *sc, d.out, static_cast<int>(layout.hunters.size()));
  if ((*train)->world != nullptr) {
    std::fprintf(stderr, "%s\n", GeometryBytesText(*(*train)->world).c_str());
  }
  if (tc.dagger.active()) {
    std::fprintf(stderr, "DAgger: %s labels every observation of the learner's episodes; %s\n",
                 tc.dagger.expert_name.c_str(),
                 tc.dagger.sac ? "SAC with the labels as its cloning target"
                               : "the actors imitate, the critics are not trained");
  }
  auto result = learner::IsOnPolicy(tc.algorithm)
                    ? learner::TrainOnPolicy((*train)->env(), (*eval)->env(), tc)
                    : learner::Train((*train)->env(), (*eval)->env(), tc);
  if (!result.ok()) return Fail(result.status(), false);
  PrintTrainResult(*result, **train, tc.predictor);
  return 0;
}

}  // namespace auvhunt::cli
