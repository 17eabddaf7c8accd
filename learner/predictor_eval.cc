#include "learner/predictor_eval.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "common/status_macros.h"
#include "learner/group_state.h"
#include "learner/predictors.h"

namespace auvhunt::learner {

absl::StatusOr<std::vector<PredictorReport>> EvaluatePredictors(
    const std::vector<sim::RecordedEpisode>& episodes, const sim::DelayConfig& delay,
    const std::vector<std::string>& names, double dt) {
  std::vector<PredictorReport> reports;
  for (const auto& name : names) {
    ASSIGN_OR_RETURN(std::unique_ptr<StatePredictor> predictor, MakePredictor(name, dt));
    PredictorReport report;
    report.name = name;
    double error_sum = 0.0, seconds = 0.0;
    long long count = 0, predictions = 0;
    std::map<int, double> sums;
    for (const auto& episode : episodes) {
      const auto& frames = episode.frames;
      if (frames.empty()) continue;
      const int hunters = static_cast<int>(frames.front().hunters.size());
      for (int j = 0; j < hunters; ++j) {
        predictor->Reset();
        int next_send = 0;
        for (int t = 0; t < static_cast<int>(frames.size()); ++t) {
          // Deliver every packet sent at s (s % P == 0) with s + L ≤ t.
          while (next_send + delay.latency <= t && next_send < static_cast<int>(frames.size())) {
            predictor->Receive(Packet{next_send, frames[next_send].hunters[j]});
            next_send += delay.update_period;
          }
          if (next_send == 0) continue;  // nothing has arrived yet
          const int newest = next_send - delay.update_period;
          const int age = t - newest;
          const auto& truth = frames[t].hunters[j];
          const auto start = std::chrono::steady_clock::now();
          const sim::VehicleState guess = predictor->Predict(t, truth);
          seconds +=
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          ++predictions;
          const double error = (guess.position - truth.position).norm();
          sums[age] += error;
          report.samples_by_age[age]++;
          if (age >= 1) {
            error_sum += error;
            ++count;
          }
        }
      }
    }
    for (const auto& [age, sum] : sums) {
      report.mean_error_by_age[age] = sum / report.samples_by_age[age];
    }
    report.mean_error = count > 0 ? error_sum / count : 0.0;
    report.microseconds_per_prediction = predictions > 0 ? 1e6 * seconds / predictions : 0.0;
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
  ASSIGN_OR_RETURN(std::unique_ptr<GroupPredictor> model, GroupPredictor::Create(config));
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
