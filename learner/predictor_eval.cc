#include "learner/predictor_eval.h"

#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "learner/group_predictor_factory.h"
#include "learner/group_state.h"
#include "learner/predictors.h"
#include "sim/acoustic_links.h"
#include "sim/env_config.h"

namespace auvhunt::learner {

namespace {

// One link of a recorded episode to replay: the sender and, for every step t
// of the episode, the step whose state of the sender the link holds at t.
struct LinkReplay {
  int sender = 0;
  std::vector<int> observed;  // [frames]
};

// The links of `episode` under `delay`. A uniform channel's links are all
// alike, so each sender is replayed once; otherwise every (receiver, sender)
// link, through the channel itself seeded as the episode seeded it.
std::vector<LinkReplay> ReplayLinks(const sim::RecordedEpisode& episode,
                                    const sim::DelayConfig& delay) {
  const int frames = static_cast<int>(episode.frames.size());
  const int hunters = static_cast<int>(episode.frames.front().hunters.size());
  std::vector<LinkReplay> links;
  if (sim::IsUniform(delay)) {
    for (int j = 0; j < hunters; ++j) {
      LinkReplay link{j, std::vector<int>(frames)};
      for (int t = 0; t < frames; ++t) link.observed[t] = sim::ObservedStep(delay, t);
      links.push_back(std::move(link));
    }
    return links;
  }
  std::vector<std::pair<int, int>> pairs;  // (receiver, sender), by sender
  for (int j = 0; j < hunters; ++j) {
    for (int i = 0; i < hunters; ++i) {
      if (i != j) pairs.push_back({i, j});
    }
  }
  for (const auto& [i, j] : pairs) links.push_back(LinkReplay{j, {}});
  sim::AcousticLinks channel(delay, hunters);
  channel.Reset(episode.summary.seed);
  for (int t = 0; t < frames; ++t) {
    if (t > 0) channel.Advance();
    for (size_t k = 0; k < pairs.size(); ++k) {
      links[k].observed.push_back(channel.ObservedStep(pairs[k].first, pairs[k].second));
    }
  }
  return links;
}

// Error sums of one predictor, by the age of the information it had.
struct ErrorTally {
  std::map<int, double> sums;
  std::map<int, int> samples;
  double error_sum = 0.0;  // age >= 1
  long long count = 0;     // age >= 1
  long long predictions = 0;
  double seconds = 0.0;
};

// Replays one link into `predictor` (reset first) from step `first` on: it
// receives each newer packet the link brings and predicts every step.
void ReplayLink(const sim::RecordedEpisode& episode, const LinkReplay& link, int first,
                StatePredictor* predictor, ErrorTally* tally) {
  predictor->Reset();
  int delivered = -1;
  for (int t = first; t < static_cast<int>(episode.frames.size()); ++t) {
    const int seen = link.observed[t];
    if (seen > delivered) {
      predictor->Receive(Packet{seen, episode.frames[seen].hunters[link.sender]});
      delivered = seen;
    }
    const int age = t - seen;
    const auto& truth = episode.frames[t].hunters[link.sender];
    const auto start = std::chrono::steady_clock::now();
    const sim::VehicleState guess = predictor->Predict(t, truth);
    tally->seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++tally->predictions;
    const double error = (guess.position - truth.position).norm();
    tally->sums[age] += error;
    tally->samples[age]++;
    if (age >= 1) {
      tally->error_sum += error;
      ++tally->count;
    }
  }
}

}  // namespace

absl::StatusOr<std::vector<PredictorReport>> EvaluatePredictors(
    const std::vector<sim::RecordedEpisode>& episodes, const sim::DelayConfig& delay,
    const std::vector<std::string>& names, double dt) {
  sim::EpisodeConfig checked;  // the delay is checked as an episode's
  checked.delay = delay;
  RETURN_IF_ERROR(checked.Validate());
  std::vector<std::vector<LinkReplay>> links;  // per episode
  for (const auto& episode : episodes) {
    links.push_back(episode.frames.empty() ? std::vector<LinkReplay>{}
                                           : ReplayLinks(episode, delay));
  }
  std::vector<PredictorReport> reports;
  for (const auto& name : names) {
    ASSIGN_OR_RETURN(std::unique_ptr<StatePredictor> predictor, MakePredictor(name, dt));
    ErrorTally tally;
    for (size_t e = 0; e < episodes.size(); ++e) {
      // Before step L the warm-up rule shows states no packet brought.
      for (const LinkReplay& link : links[e]) {
        ReplayLink(episodes[e], link, delay.latency, predictor.get(), &tally);
      }
    }
    PredictorReport report;
    report.name = name;
    report.samples_by_age = tally.samples;
    for (const auto& [age, sum] : tally.sums) {
      report.mean_error_by_age[age] = sum / tally.samples[age];
    }
    report.mean_error = tally.count > 0 ? tally.error_sum / tally.count : 0.0;
    report.microseconds_per_prediction =
        tally.predictions > 0 ? 1e6 * tally.seconds / tally.predictions : 0.0;
    reports.push_back(std::move(report));
  }
  return reports;
}

absl::StatusOr<PredictorReport> EvaluateGroupPredictor(
    const std::vector<sim::RecordedEpisode>& training,
    const std::vector<sim::RecordedEpisode>& episodes, const sim::DelayConfig& delay,
    const geometry::Box& volume, const GroupPredictorConfig& config, int train_steps) {
  if (delay.update_period != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(config.kind, " needs update_period 1 (consecutive packets)"));
  }
  // It predicts the whole group from one delay, as PredictingEnv does.
  if (delay.loss_probability != 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("delay.loss_probability: ", config.kind,
                                                   " needs a lossless channel (0), got ",
                                                   delay.loss_probability));
  }
  if (delay.extra_latency_max != 0) {
    return absl::InvalidArgumentError(absl::StrCat("delay.extra_latency_max: ", config.kind,
                                                   " needs a lossless channel (0), got ",
                                                   delay.extra_latency_max));
  }
  ASSIGN_OR_RETURN(std::unique_ptr<GroupPredictor> model, MakeGroupPredictor(config));
  GroupStateScale scale;
  scale.volume = volume;
  const int n = config.state_dim;
  // Encoded group states of an episode, [T][n].
  auto encode = [&](const sim::RecordedEpisode& e) -> absl::StatusOr<std::vector<float>> {
    std::vector<float> out(e.frames.size() * n);
    for (size_t t = 0; t < e.frames.size(); ++t) {
      if (static_cast<int>(e.frames[t].hunters.size()) * kGroupNumbersPerHunter != n) {
        return absl::InvalidArgumentError(absl::StrCat("state_dim ", n, " does not fit ",
                                                       e.frames[t].hunters.size(), " hunters"));
      }
      EncodeGroupState(e.frames[t].hunters, scale, out.data() + t * n);
    }
    return out;
  };
  for (const auto& e : training) {
    ASSIGN_OR_RETURN(std::vector<float> s, encode(e));
    for (size_t t = 1; t < e.frames.size(); ++t) {
      model->AddPair(s.data() + (t - 1) * n, s.data() + t * n);
    }
  }
  for (int i = 0; i < train_steps; ++i) model->TrainStep();

  PredictorReport report;
  report.name = config.kind;
  report.train_steps = static_cast<int>(model->num_train_steps());
  const int latency = delay.latency;
  double error_sum = 0.0, seconds = 0.0;
  long long count = 0, accepted_count = 0;
  for (const auto& e : episodes) {
    const int frames = static_cast<int>(e.frames.size());
    const int first = latency + 1;  // the first step with a pair received
    if (frames <= first) continue;
    ASSIGN_OR_RETURN(std::vector<float> s, encode(e));
    const int rows = frames - first;
    std::vector<float> out(static_cast<size_t>(rows) * n);
    std::vector<uint8_t> accepted(rows);
    // Row r predicts step t = first + r from the pair (t − L − 1, t − L).
    const auto start = std::chrono::steady_clock::now();
    model->Predict(s.data(), s.data() + n, rows, latency, out.data(), accepted.data());
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int hunters = n / kGroupNumbersPerHunter;
    for (int r = 0; r < rows; ++r) {
      const int t = first + r;
      accepted_count += accepted[r];
      for (int j = 0; j < hunters; ++j) {
        const sim::Vec3 guess =
            DecodeHunter(out.data() + static_cast<size_t>(r) * n, j, scale).position;
        const double error = (guess - e.frames[t].hunters[j].position).norm();
        report.mean_error_by_age[latency] += error;
        report.samples_by_age[latency]++;
        error_sum += error;
        ++count;
      }
    }
  }
  if (count > 0) report.mean_error_by_age[latency] /= report.samples_by_age[latency];
  report.mean_error = latency >= 1 && count > 0 ? error_sum / count : 0.0;
  const long long predictions = count / std::max(1, n / kGroupNumbersPerHunter);
  report.microseconds_per_prediction = predictions > 0 ? 1e6 * seconds / predictions : 0.0;
  report.acceptance = predictions > 0 ? static_cast<double>(accepted_count) / predictions : 0.0;
  return report;
}

}  // namespace auvhunt::learner
