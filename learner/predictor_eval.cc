#include "learner/predictor_eval.h"

#include <chrono>

#include "common/status_macros.h"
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

}  // namespace auvhunt::learner
