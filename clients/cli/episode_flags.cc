#include "clients/cli/episode_flags.h"

#include <CLI/CLI.hpp>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/status_macros.h"

namespace auvhunt::cli {
namespace {

std::string WarmupName(sim::Warmup w) { return w == sim::Warmup::kHold ? "hold" : "true"; }

// Sets `*field` to `value` when `option` was passed, noting a change.
template <typename T>
void Override(const CLI::Option* option, const char* flag, const T& value, T* field,
              const std::string& adopted_from, std::vector<std::string>* overrides) {
  if (option == nullptr || option->count() == 0) return;
  if (!adopted_from.empty() && overrides != nullptr && !(*field == value)) {
    std::ostringstream note;
    note << std::boolalpha << flag << " " << value << " (" << adopted_from << " has " << *field
         << ")";
    overrides->push_back(note.str());
  }
  *field = value;
}

}  // namespace

void EpisodeFlags::Register(CLI::App* command, const sim::EpisodeConfig& defaults,
                            const std::string& reward_default_why) {
  values_ = defaults;
  warmup_ = WarmupName(defaults.delay.warmup);
  reward_ = sim::RewardPresetName(defaults.reward);
  sim::DelayConfig& d = values_.delay;
  delay_ = command->add_option("--delay", d.latency, "acoustic latency L in steps")
               ->capture_default_str()
               ->check(CLI::Range(0, 100));
  update_period_ =
      command->add_option("--update-period", d.update_period, "collaborator update period in steps")
          ->capture_default_str()
          ->check(CLI::Range(1, 100));
  warmup_flag_ = command
                     ->add_option("--delay-warmup", warmup_,
                                  "collaborators before the first packet arrives: true | hold")
                     ->capture_default_str();
  loss_ = command
              ->add_option("--loss", d.loss_probability,
                           "acoustic packet loss probability per link, [0, 1)")
              ->capture_default_str();
  extra_latency_ = command
                       ->add_option("--extra-latency", d.extra_latency_max,
                                    "random extra latency per packet, uniform 0..N steps")
                       ->capture_default_str();
  reward_flag_ =
      command
          ->add_option("--reward", reward_,
                       absl::StrCat("paper | shaped | progress | team "
                                    "(docs/model.md#rewards)",
                                    reward_default_why.empty() ? "" : "; ", reward_default_why))
          ->capture_default_str();
  evader_velocity_ = command->add_flag(
      "--evader-velocity", values_.evader_velocity,
      "observation variant: the evader's horizontal velocity in the hunter's frame, from its "
      "two newest observations (2 more numbers per hunter)");
  ring_progress_ = command->add_flag(
      "--ring-progress", values_.ring_progress,
      "observation variant: the ring's closing progress as the scripted hunters' filter holds it "
      "(1 more number per hunter)");
  ring_gaps_ = command->add_flag(
      "--ring-gaps", values_.ring_gaps,
      "observation variant: the angles around the evader to the nearest collaborator on either "
      "side and the ring's largest gap (3 more numbers per hunter, docs/model.md#observation)");
  team_potential_ = command->add_flag(
      "--team-potential", values_.team_potential,
      "reward team: add the team capture margin (farthest hunter, bearing gap) to the potential");
  relative_bearing_ = command->add_flag("--relative-bearing", values_.relative_bearing,
                                        "observation variant: bearings relative to the heading "
                                        "(phi - psi)");
}

absl::Status EpisodeFlags::Apply(sim::EpisodeConfig* episode, const std::string& adopted_from,
                                 std::vector<std::string>* overrides) const {
  sim::DelayConfig& d = episode->delay;
  Override(delay_, "--delay", values_.delay.latency, &d.latency, adopted_from, overrides);
  Override(update_period_, "--update-period", values_.delay.update_period, &d.update_period,
           adopted_from, overrides);
  Override(loss_, "--loss", values_.delay.loss_probability, &d.loss_probability, adopted_from,
           overrides);
  Override(extra_latency_, "--extra-latency", values_.delay.extra_latency_max, &d.extra_latency_max,
           adopted_from, overrides);
  if (warmup_flag_ != nullptr && warmup_flag_->count() > 0) {
    if (warmup_ != "true" && warmup_ != "hold") {
      return absl::InvalidArgumentError("--delay-warmup: must be 'true' or 'hold'");
    }
    std::string now = WarmupName(d.warmup);
    Override(warmup_flag_, "--delay-warmup", warmup_, &now, adopted_from, overrides);
    d.warmup = now == "hold" ? sim::Warmup::kHold : sim::Warmup::kTrue;
  }
  if (reward_flag_ != nullptr && reward_flag_->count() > 0) {
    sim::RewardPreset preset;
    if (auto s = sim::ParseRewardPreset(reward_, &preset); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("--", s.message()));
    }
    std::string now = sim::RewardPresetName(episode->reward);
    Override(reward_flag_, "--reward", reward_, &now, adopted_from, overrides);
    episode->reward = preset;
  }
  Override(relative_bearing_, "--relative-bearing", values_.relative_bearing,
           &episode->relative_bearing, adopted_from, overrides);
  Override(evader_velocity_, "--evader-velocity", values_.evader_velocity,
           &episode->evader_velocity, adopted_from, overrides);
  Override(ring_progress_, "--ring-progress", values_.ring_progress, &episode->ring_progress,
           adopted_from, overrides);
  Override(ring_gaps_, "--ring-gaps", values_.ring_gaps, &episode->ring_gaps, adopted_from,
           overrides);
  Override(team_potential_, "--team-potential", values_.team_potential, &episode->team_potential,
           adopted_from, overrides);
  if (episode->team_potential && episode->reward != sim::RewardPreset::kTeam) {
    return absl::InvalidArgumentError("--team-potential: needs --reward team");
  }
  return absl::OkStatus();
}

std::string EpisodeFlags::WithFlag(const std::string& message) {
  static constexpr std::pair<const char*, const char*> kFlags[] = {
      {"episode.delay.latency", "--delay"},
      {"episode.delay.update_period", "--update-period"},
      {"episode.delay.warmup", "--delay-warmup"},
      {"episode.delay.loss_probability", "--loss"},
      {"episode.delay.extra_latency_max", "--extra-latency"},
      {"episode.reward", "--reward"},
      {"episode.relative_bearing", "--relative-bearing"},
      {"episode.team_potential", "--team-potential"},
      {"episode.evader_velocity", "--evader-velocity"},
      {"episode.ring_progress", "--ring-progress"},
      {"episode.ring_gaps", "--ring-gaps"}};
  for (const auto& [field, flag] : kFlags) {
    const size_t at = message.find(field);
    if (at != std::string::npos && message.compare(at + std::strlen(field), 4, " is ") == 0) {
      return absl::StrCat(message, " (", flag, ")");
    }
  }
  return message;
}

void AddBackendFlag(CLI::App* command, std::string* backend) {
  command
      ->add_option("--backend", *backend,
                   "the worlds' sonar and collision back-end: auto | exact | octree | bullet "
                   "(exact and bullet give the same episodes; auto picks bullet from 32 "
                   "obstacles)")
      ->capture_default_str();
}

}  // namespace auvhunt::cli
