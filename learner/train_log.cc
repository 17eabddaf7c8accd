#include "learner/train_log.h"

#include <algorithm>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/atomic_file.h"
#include "common/status_macros.h"
#include "sim/outcome.h"

namespace auvhunt::learner {

absl::StatusOr<std::unique_ptr<CsvLog>> CsvLog::Open(const std::string& path,
                                                     const std::string& header,
                                                     const KeptRows& kept) {
  std::string start = header + "\n";
  if (kept.max_rows > 0) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    for (int64_t rows = 0; rows < kept.max_rows && std::getline(in, line); ++rows) {
      if (in.eof()) break;  // no newline: a row torn by a kill
      int64_t first = 0;
      if (!absl::SimpleAtoi(line.substr(0, line.find(',')), &first)) break;
      if (first > kept.max_first_column) continue;
      absl::StrAppend(&start, line, kept.row_suffix, "\n");
    }
  }
  RETURN_IF_ERROR(WriteFileAtomically(path, start));
  std::unique_ptr<CsvLog> log(new CsvLog());
  log->out_.open(path, std::ios::app);
  if (!log->out_) return absl::InternalError(absl::StrCat(path, ": cannot open for appending"));
  return log;
}

void CsvLog::Row(const std::string& row) {
  out_ << row << "\n";
  out_.flush();
}

std::string MetricsHeader(bool with_level) {
  std::string header = "episode,seed_episode,outcome,steps,reward_per_step,return";
  for (int k = 0; k < sim::kNumRewardTerms; ++k) {
    absl::StrAppend(&header, ",", sim::RewardTermName(k));
  }
  absl::StrAppend(&header, ",env_steps,updates,critic_loss,actor_loss,alpha,entropy,wall_s");
  if (with_level) absl::StrAppend(&header, ",level");
  return header;
}

std::string EvalHeader() { return "episode,success,low,high,mean_steps,mean_reward_per_step"; }

std::string EvalRow(int episodes, const sim::Proportion& success, double mean_steps,
                    double mean_reward_per_step) {
  return absl::StrFormat("%d,%.4f,%.4f,%.4f,%.1f,%.4f", episodes, success.rate, success.low,
                         success.high, mean_steps, mean_reward_per_step);
}

std::string MetricsRow(const EpisodeRow& r) {
  const sim::EpisodeSummary& e = *r.summary;
  std::string row = absl::StrFormat("%d,%d,%s,%d,%.5f,%.3f", r.index, r.seed_episode,
                                    r.level_capture ? "level_capture" : sim::OutcomeName(e.outcome),
                                    e.steps, e.mean_reward_per_step, e.mean_return);
  for (int t = 0; t < sim::kNumRewardTerms; ++t)
    absl::StrAppendFormat(&row, ",%.3f", r.term_sums[t]);
  absl::StrAppendFormat(&row, ",%d,%d,%.4f,%.4f,%.5f,%.3f,%.1f", r.env_steps, r.updates,
                        r.stats.critic_loss, r.stats.actor_loss, r.stats.alpha, r.stats.entropy,
                        r.wall_s);
  if (r.level >= 0) absl::StrAppendFormat(&row, ",%d", r.level);
  return row;
}

void EpisodeTermSums::Add(const sim::BatchStep& step) {
  const size_t envs = sums_.size() / sim::kNumRewardTerms;
  for (size_t k = 0; k < envs; ++k) {
    for (int i = 0; i < hunters_; ++i) {
      const float* terms = &step.reward_terms[(k * hunters_ + i) * sim::kNumRewardTerms];
      for (int t = 0; t < sim::kNumRewardTerms; ++t) {
        sums_[k * sim::kNumRewardTerms + t] += terms[t] / hunters_;
      }
    }
  }
}

void EpisodeTermSums::Clear(int env) {
  std::fill_n(sums_.begin() + static_cast<size_t>(env) * sim::kNumRewardTerms, sim::kNumRewardTerms,
              0.0);
}

std::string ProgressLine(const ProgressInfo& p) {
  std::string line = absl::StrFormat(
      "  episode %d/%d | %d transitions | %d updates | success(last %d) %d | reward/step %.3f",
      p.episodes, p.target, p.env_steps, p.updates, p.recent, p.recent_successes,
      p.reward_per_step);
  if (!p.alpha_name.empty()) absl::StrAppendFormat(&line, " | %s %.3f", p.alpha_name, p.alpha);
  absl::StrAppendFormat(&line, " | %.0f steps/s", p.steps_per_s);
  if (p.guide_handover >= 0) absl::StrAppendFormat(&line, " | guide H %d", p.guide_handover);
  absl::StrAppend(&line, p.curriculum);
  absl::StrAppend(&line, " | ETA ", FormatDuration(p.eta_s));
  return line;
}

double EtaSeconds(double per_episode_s, int left, double cap_s, double elapsed_s) {
  const double eta = per_episode_s * std::max(0, left);
  return cap_s > 0 ? std::min(eta, std::max(0.0, cap_s - elapsed_s)) : eta;
}

std::string FormatDuration(double s) {
  if (s < 90) return absl::StrFormat("%.0f s", s);
  if (s < 5400) return absl::StrFormat("%.0f min", s / 60);
  return absl::StrFormat("%.1f h", s / 3600);
}

}  // namespace auvhunt::learner
