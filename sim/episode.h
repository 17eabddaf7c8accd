// One hunting episode (docs/model.md, #vehicles-and-control to
// #capture-rule-and-termination): its vehicles, clock, delay history and random
// generator over a shared immutable World. Not thread-safe; a batch steps
// different episodes on different threads.
#ifndef AUVHUNT_SIM_EPISODE_H_
#define AUVHUNT_SIM_EPISODE_H_

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "geometry/world.h"
#include "sim/acoustic_links.h"
#include "sim/current.h"
#include "sim/difficulty.h"
#include "sim/env_config.h"
#include "sim/evader.h"
#include "sim/observation_codec.h"
#include "sim/outcome.h"
#include "sim/ring_progress.h"
#include "sim/rules.h"
#include "sim/vehicle.h"

namespace auvhunt::sim {

// What one step (or reset) of one episode produced, per hunter.
struct EpisodeStep {
  std::vector<float> reward;        // [H]
  std::vector<float> reward_terms;  // [H][kNumRewardTerms]
  Outcome outcome = Outcome::kNone;
  bool terminated = false;  // ended by anything but the step limit
  bool truncated = false;   // ended by the step limit
};

// One recorded frame of a trajectory: the state after step t, what each
// hunter's sonar saw there, how old its news of each collaborator was, and
// the reward terms of the step that led to it.
struct TrajectoryFrame {
  int t = 0;
  std::vector<VehicleState> hunters;
  Vec3 evader = Vec3::Zero();
  std::vector<geometry::SonarReading> sonar;  // [H]
  std::vector<float> information_ages;        // [H][H − 1], as WriteInformationAges
  std::vector<float> reward_terms;            // [H][kNumRewardTerms]; empty at t = 0
};

class Episode {
 public:
  // `world` must outlive the episode; `config` must be valid.
  Episode(std::shared_ptr<const geometry::World> world, const EpisodeConfig& config);
  // The world the episode runs in.
  const std::shared_ptr<const geometry::World>& world() const { return world_; }

  const EnvSpec& spec() const { return spec_; }
  int num_hunters() const { return num_hunters_; }

  // Starts a new episode from the layout's starts (jittered when configured)
  // using `seed`. Clears the delay history and the recorded trajectory.
  void Reset(uint64_t seed);
  // The difficulty of the episodes started from now on (the default: the
  // scenario's own rule, starts and evader speed). Must be valid.
  void set_difficulty(const Difficulty& difficulty);
  const Difficulty& difficulty() const { return difficulty_; }
  // The capture rule in force (the layout's under the difficulty).
  const geometry::CaptureSpec& capture_rule() const { return capture_; }

  // Advances one decision step with actions [H][3] in [−1, 1] (finite values
  // outside are clipped; the caller rejects NaN/Inf). Must not be called
  // after the episode ended.
  void Step(const float* actions, EpisodeStep* out);

  // The current observation of every hunter, [H][spec().observation_size()].
  void WriteObservation(float* out) const;
  // The global true state, [spec().global_state_size()].
  void WriteGlobalState(float* out) const;
  // Age (steps) of each hunter's information about each collaborator, in the
  // cyclic order of the observation: [H][H − 1].
  void WriteInformationAges(float* out) const;

  int t() const { return t_; }
  uint64_t seed() const { return seed_; }
  bool done() const { return outcome_ != Outcome::kNone; }
  Outcome outcome() const { return outcome_; }
  // Step at which some hunter first came within the evader's perception
  // range (−1 if never).
  int first_detection_step() const { return first_detection_; }
  // Per-hunter return so far.
  const std::vector<double>& returns() const { return returns_; }
  const std::vector<VehicleState>& hunters() const { return hunters_; }
  const EvaderState& evader() const { return evader_; }
  int max_steps() const { return max_steps_; }

  // Trajectory recording (off by default).
  void set_record(bool record) { record_ = record; }
  const std::vector<TrajectoryFrame>& trajectory() const { return frames_; }

 private:
  void StartPositions();
  // Scales hunter `i`'s horizontal offset from `evader_start` by the
  // difficulty's start_scale, then moves it back out along that line until it
  // is clear (Difficulty::start_scale).
  Vec3 ScaledStart(int i, const Vec3& start, const Vec3& evader_start, double clearance) const;
  void ComputeSonar();
  // Appends the current state; `step` is the step that led to it (null at
  // the reset).
  void Record(const EpisodeStep* step);
  bool Captured() const;
  void ComputeRewards(const std::vector<double>& prev_target_dist, double prev_centroid_dist,
                      EpisodeStep* out);
  double CentroidToEvader() const;
  // Writes hunter `hunter`'s observation with ring progress `progress`.
  void EncodeHunter(int hunter, double progress, float* out) const;
  // The ring_progress variant: steps every hunter's progress on its new
  // observation.
  void StepRingProgress();
  // True when a hunter's capsule moving from `from` to `to` over one sub-step
  // touches an obstacle (where it is at the sub-step's end, or swept along
  // the sub-step when the relative motion is too long for one check).
  bool ObstacleContact(const geometry::Pose& from, const geometry::Pose& to, double from_time_s,
                       double to_time_s) const;

  std::shared_ptr<const geometry::World> world_;
  EpisodeConfig config_;
  EnvSpec spec_;
  std::unique_ptr<const ObservationCodec> codec_;
  HunterDynamics dynamics_;
  EvaderPolicy evader_policy_;
  CurrentField current_;
  int num_hunters_;
  int max_steps_;
  int substeps_;

  Difficulty difficulty_;
  geometry::CaptureSpec capture_;  // the layout's rule under difficulty_

  // Mutable episode state.
  uint64_t seed_ = 0;
  std::mt19937_64 rng_;
  int t_ = 0;
  Outcome outcome_ = Outcome::kNone;
  int first_detection_ = -1;
  std::vector<VehicleState> hunters_;
  std::vector<ControllerState> controllers_;
  std::vector<ControlRefs> refs_;
  EvaderState evader_;
  Vec3 evader_seen_before_ = Vec3::Zero();  // the evader at the previous observation
  double evader_speed_ = 1.0;               // m/s, the evader_velocity variant's scale
  std::vector<geometry::SonarReading> sonar_;
  geometry::SonarScratch sonar_scratch_;  // the hunters' casts reuse it
  std::vector<double> returns_;
  // history_[s % history_.size()] holds the hunters' states at step s.
  std::vector<std::vector<VehicleState>> history_;
  AcousticLinks links_;  // which step each hunter holds of each collaborator
  mutable std::vector<Vec3> scratch_positions_;
  std::vector<geometry::Pose> scratch_poses_;  // each hunter's pose before a sub-step
  mutable std::vector<Vec3> scratch_mates_;  // one hunter's collaborators as it last heard of them
  std::unique_ptr<RingProgressFilter> ring_progress_;  // the ring_progress variant only
  std::vector<float> scratch_observation_;             // one hunter's, for the filter
  RewardInputs reward_inputs_;
  bool record_ = false;
  std::vector<TrajectoryFrame> frames_;
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_EPISODE_H_
