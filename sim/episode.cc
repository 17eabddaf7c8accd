#include "sim/episode.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/angles.h"
#include "common/check.h"
#include "sim/delay.h"
#include "sim/rules.h"

namespace auvhunt::sim {
namespace {

constexpr double kDetectionRange = 50.0;  // first detection range (m)

}  // namespace

Episode::Episode(std::shared_ptr<const geometry::World> world, const EpisodeConfig& config)
    : world_(std::move(world)),
      config_(config),
      dynamics_(config.vehicle),
      evader_policy_(world_.get()),
      current_(world_->layout().current, world_->volume().min.z(), world_->volume().Size().z()),
      num_hunters_(static_cast<int>(world_->layout().hunters.size())),
      max_steps_(config.max_steps > 0 ? config.max_steps : world_->layout().max_steps),
      substeps_(dynamics_.SubStepsPerStep(config.dt)),
      links_(config.delay, num_hunters_) {
  AUVHUNT_CHECK(config_.Validate().ok());
  EpisodeConfig resolved = config_;
  resolved.max_steps = max_steps_;
  resolved.vehicle = dynamics_.params();
  spec_ = MakeEnvSpec(num_hunters_, resolved, world_->volume(), world_->options().sonar);
  codec_ = std::make_unique<ObservationCodec>(spec_);
  hunters_.resize(num_hunters_);
  controllers_.resize(num_hunters_);
  refs_.resize(num_hunters_);
  sonar_.resize(num_hunters_);
  returns_.assign(num_hunters_, 0.0);
  // A lossy link may hold the start state to the end: keep the whole episode.
  const int kept = config_.delay.loss_probability > 0.0 ? max_steps_ : MaxAge(config_.delay);
  history_.assign(kept + 1, std::vector<VehicleState>(num_hunters_));
  scratch_positions_.resize(num_hunters_);
  scratch_mates_.resize(num_hunters_);
  scratch_poses_.resize(num_hunters_);
  if (config_.ring_progress) {
    ring_progress_ = std::make_unique<RingProgressFilter>(spec_);
    scratch_observation_.resize(spec_.observation_size());
  }
  capture_ = world_->layout().capture;
}

void Episode::set_difficulty(const Difficulty& difficulty) {
  AUVHUNT_CHECK(difficulty.Validate().ok());
  difficulty_ = difficulty;
  capture_ = ApplyDifficulty(world_->layout().capture, difficulty);
}

Vec3 Episode::ScaledStart(int i, const Vec3& start, const Vec3& evader_start,
                          double clearance) const {
  const double s = difficulty_.start_scale;
  if (s >= 1.0) return start;
  const geometry::Box& vol = world_->volume();
  const double obstacle_gap = std::max(2.0, clearance);
  const double hunter_gap = std::max(4.0, 2 * clearance);
  auto at = [&](double scale) {
    return Vec3(evader_start.x() + scale * (start.x() - evader_start.x()),
                evader_start.y() + scale * (start.y() - evader_start.y()), start.z());
  };
  // Outwards from s in 1 % steps of the offset, back to the unscaled start.
  for (double scale = s; scale < 1.0; scale += 0.01) {
    const Vec3 p = at(scale);
    bool ok = vol.Contains(p) && !world_->PointInObstacle(p, obstacle_gap);
    for (int j = 0; ok && j < i; ++j) ok = (hunters_[j].position - p).norm() >= hunter_gap;
    if (ok) return p;
  }
  return start;
}

void Episode::StartPositions() {
  const auto& layout = world_->layout();
  const geometry::Box& vol = layout.volume;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto jitter = [&](const Vec3& p) {
    return Vec3(p.x() + 10 * unit(rng_), p.y() + 10 * unit(rng_), p.z() + 5 * unit(rng_));
  };
  const double clearance =
      0.5 * world_->options().capsule.length + world_->options().capsule.radius;

  // Evader first: hunters face its (jittered) start.
  Vec3 evader_start = layout.evader.start;
  double evader_turn = 0.0;
  if (config_.jitter) {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const Vec3 p = jitter(layout.evader.start);
      if (vol.Contains(p) && !world_->PointInObstacle(p, 1.0)) {
        evader_start = p;
        break;
      }
    }
    evader_turn = DegToRad(30.0) * unit(rng_);
  }
  evader_ = evader_policy_.Start(evader_start);
  evader_seen_before_ = evader_.position;  // the first observation's velocity is 0
  evader_speed_ = std::max(1e-6, layout.evader.speed_kn * 0.514444);
  if (evader_turn != 0.0) {
    evader_.velocity = Eigen::AngleAxisd(evader_turn, Vec3::UnitZ()) * evader_.velocity;
  }
  evader_.velocity *= difficulty_.evader_speed_scale;

  for (int i = 0; i < num_hunters_; ++i) {
    const auto& start = layout.hunters[i];
    VehicleState s;
    s.position = start.pos;
    for (int attempt = 0; config_.jitter && attempt < 1000; ++attempt) {
      const Vec3 p = jitter(start.pos);
      bool ok = vol.Contains(p) && !world_->PointInObstacle(p, clearance);
      for (int j = 0; ok && j < i; ++j) ok = (hunters_[j].position - p).norm() > 2 * clearance;
      if (ok) {
        s.position = p;
        break;
      }
    }
    s.position = ScaledStart(i, s.position, evader_.position, clearance);
    const Vec3 to_evader = evader_.position - s.position;
    s.heading = start.heading_deg ? WrapAngle(DegToRad(*start.heading_deg))
                                  : std::atan2(to_evader.y(), to_evader.x());
    if (config_.jitter) s.heading = WrapAngle(s.heading + DegToRad(30.0) * unit(rng_));
    hunters_[i] = s;
    controllers_[i] = ControllerState{};
  }
}

void Episode::Reset(uint64_t seed) {
  seed_ = seed;
  rng_.seed(seed);
  t_ = 0;
  outcome_ = Outcome::kNone;
  first_detection_ = -1;
  std::fill(returns_.begin(), returns_.end(), 0.0);
  StartPositions();
  for (auto& h : history_) h = hunters_;
  links_.Reset(seed);
  ComputeSonar();
  for (int i = 0; i < num_hunters_; ++i) scratch_positions_[i] = hunters_[i].position;
  if (evader_policy_.PerceivesAny(evader_.position, scratch_positions_)) first_detection_ = 0;
  if (ring_progress_) {
    ring_progress_->Reset();
    StepRingProgress();
  }
  frames_.clear();
  if (record_) Record(nullptr);
}

void Episode::ComputeSonar() {
  for (int i = 0; i < num_hunters_; ++i) {
    sonar_[i] = world_->CastSonar(geometry::Pose{hunters_[i].position, hunters_[i].heading},
                                  geometry::SonarBackend::kAuto, t_ * config_.dt, &sonar_scratch_);
  }
}

void Episode::Record(const EpisodeStep* step) {
  TrajectoryFrame f;
  f.t = t_;
  f.hunters = hunters_;
  f.evader = evader_.position;
  f.sonar = sonar_;
  f.information_ages.resize(static_cast<size_t>(num_hunters_) * (num_hunters_ - 1));
  WriteInformationAges(f.information_ages.data());
  if (step != nullptr) f.reward_terms = step->reward_terms;
  frames_.push_back(std::move(f));
}

double Episode::CentroidToEvader() const {
  Vec3 c = Vec3::Zero();
  for (const auto& h : hunters_) c += h.position;
  c /= num_hunters_;
  return (c - evader_.position).norm();
}

bool Episode::Captured() const {
  for (int i = 0; i < num_hunters_; ++i) scratch_positions_[i] = hunters_[i].position;
  return IsCaptured(capture_, scratch_positions_, evader_.position, difficulty_.hunters_required);
}

void Episode::Step(const float* actions, EpisodeStep* out) {
  AUVHUNT_CHECK(!done());
  const geometry::Box& vol = world_->volume();
  const geometry::CapsuleShape& capsule = world_->options().capsule;
  const double h = dynamics_.params().substep_s;

  // Distances before the move, for r_hunting and shaping.
  std::vector<double> prev_target(num_hunters_);
  for (int i = 0; i < num_hunters_; ++i) {
    prev_target[i] = (hunters_[i].position - evader_.position).norm();
    scratch_positions_[i] = hunters_[i].position;
  }
  const double prev_centroid = CentroidToEvader();
  evader_seen_before_ = evader_.position;
  if (config_.team_potential) {
    reward_inputs_.prev_hunters = scratch_positions_;
    reward_inputs_.prev_evader = evader_.position;
  }

  // Simultaneous decisions.
  const double t0 = t_ * config_.dt;
  const Vec3 evader_velocity =
      difficulty_.evader_speed_scale *
      evader_policy_.DecideVelocity(evader_, scratch_positions_, config_.dt, t0);
  evader_.velocity = evader_velocity;
  for (int i = 0; i < num_hunters_; ++i) {
    double a[3];
    for (int k = 0; k < 3; ++k) a[k] = actions[3 * i + k];
    refs_[i] = dynamics_.BeginStep(hunters_[i], a, &controllers_[i]);
  }

  // Integrate with collision checks at every sub-step; the first event in
  // time ends the episode, ties broken by OutcomePriority.
  Outcome event = Outcome::kNone;
  for (int k = 0; k < substeps_ && event == Outcome::kNone; ++k) {
    const double time = t0 + k * h;
    for (int i = 0; i < num_hunters_; ++i) {
      scratch_poses_[i] = geometry::Pose{hunters_[i].position, hunters_[i].heading};
      dynamics_.SubStep(refs_[i], current_.AtHunter(time, hunters_[i].position.z()), &hunters_[i],
                        &controllers_[i]);
    }
    evader_.position += h * (evader_velocity + current_.AtEvader(time, evader_.position.z()));
    Outcome found = Outcome::kNone;
    auto consider = [&found](Outcome o) {
      if (OutcomePriority(o) < OutcomePriority(found)) found = o;
    };
    const double pair_reach = capsule.length + 2 * capsule.radius;
    for (int i = 0; i < num_hunters_; ++i) {
      const geometry::Pose pose{hunters_[i].position, hunters_[i].heading};
      if (!vol.Contains(pose.position)) consider(Outcome::kOutOfBounds);
      if (ObstacleContact(scratch_poses_[i], pose, time, time + h))
        consider(Outcome::kObstacleCollision);
      for (int j = i + 1; j < num_hunters_; ++j) {
        if ((hunters_[j].position - pose.position).squaredNorm() > pair_reach * pair_reach)
          continue;
        if (geometry::CapsuleDistance(pose, {hunters_[j].position, hunters_[j].heading}, capsule) <
            0.0) {
          consider(Outcome::kHunterCollision);
        }
      }
    }
    const Vec3& e = evader_.position;
    if (e.x() < vol.min.x() || e.x() > vol.max.x() || e.y() < vol.min.y() || e.y() > vol.max.y()) {
      // Escape at the last sub-step ties with a capture at the step's end.
      if (k + 1 < substeps_ || !Captured()) consider(Outcome::kEvaderEscape);
    }
    event = found;
  }
  ++t_;
  if (event == Outcome::kNone && Captured()) event = Outcome::kCapture;
  if (event == Outcome::kNone && t_ >= max_steps_) event = Outcome::kTimeout;
  outcome_ = event;
  out->outcome = event;
  out->terminated = event != Outcome::kNone && event != Outcome::kTimeout;
  out->truncated = event == Outcome::kTimeout;

  history_[t_ % history_.size()] = hunters_;
  links_.Advance();
  ComputeSonar();
  for (int i = 0; i < num_hunters_; ++i) scratch_positions_[i] = hunters_[i].position;
  if (first_detection_ < 0) {
    for (int i = 0; i < num_hunters_; ++i) {
      if ((hunters_[i].position - evader_.position).norm() <= kDetectionRange) {
        first_detection_ = t_;
        break;
      }
    }
  }
  ComputeRewards(prev_target, prev_centroid, out);
  if (ring_progress_) StepRingProgress();
  if (record_) Record(out);
}

bool Episode::ObstacleContact(const geometry::Pose& from, const geometry::Pose& to,
                              double from_time_s, double to_time_s) const {
  // A sub-step that moves the capsule (relative to every obstacle) by at most
  // half its radius is checked at its end, which sees every contact; longer
  // relative motions (fast obstacles, strong currents, small vehicles) are
  // swept, so nothing tunnels through a thin wall. The shipped scenarios'
  // hunters stay under it.
  const double sweep = world_->MotionSweep(from, to, to_time_s - from_time_s);
  if (sweep <= 0.5 * world_->options().capsule.radius)
    return world_->CapsuleCollides(to, to_time_s);
  return world_->CheckMotion(from, to, from_time_s, to_time_s).collides;
}

void Episode::StepRingProgress() {
  for (int i = 0; i < num_hunters_; ++i) {
    EncodeHunter(i, ring_progress_->progress(i), scratch_observation_.data());
    ring_progress_->Step(i, codec_->Decode(scratch_observation_.data()));
  }
}

void Episode::ComputeRewards(const std::vector<double>& prev_target, double prev_centroid,
                             EpisodeStep* out) {
  RewardInputs& in = reward_inputs_;
  in.preset = config_.reward;
  in.gamma = config_.gamma;
  in.hunters.resize(num_hunters_);
  in.nearest_obstacle.resize(num_hunters_);
  for (int i = 0; i < num_hunters_; ++i) {
    in.hunters[i] = hunters_[i].position;
    in.nearest_obstacle[i] = sonar_[i].nearest;
  }
  in.prev_target_dist = prev_target;
  in.prev_centroid_dist = prev_centroid;
  in.evader = evader_.position;
  in.outcome = outcome_;
  in.team_potential = config_.team_potential;
  in.capture = capture_;
  in.hunters_required = difficulty_.hunters_required;
  sim::ComputeRewards(in, &out->reward, &out->reward_terms);
  for (int i = 0; i < num_hunters_; ++i) returns_[i] += out->reward[i];
}

void Episode::EncodeHunter(int i, double progress, float* out) const {
  Vec3 seen_velocity = (evader_.position - evader_seen_before_) / (config_.dt * evader_speed_);
  seen_velocity.z() = 0.0;
  for (int k = 1; k < num_hunters_; ++k) {
    const int j = (i + k) % num_hunters_;
    const int seen = links_.ObservedStep(i, j);
    scratch_mates_[k - 1] = history_[seen % history_.size()][j].position;
  }
  codec_->Encode(hunters_[i], scratch_mates_.data(), evader_.position, sonar_[i], out,
                 seen_velocity, progress);
}

void Episode::WriteObservation(float* out) const {
  const int dim = spec_.observation_size();
  for (int i = 0; i < num_hunters_; ++i) {
    EncodeHunter(i, ring_progress_ ? ring_progress_->progress(i) : 0.0, out + i * dim);
  }
}

void Episode::WriteGlobalState(float* out) const {
  codec_->EncodeGlobalState(hunters_, evader_.position, evader_.velocity,
                            static_cast<double>(t_) / max_steps_, out);
}

void Episode::WriteInformationAges(float* out) const {
  for (int i = 0; i < num_hunters_; ++i) {
    for (int k = 1; k < num_hunters_; ++k) {
      const int j = (i + k) % num_hunters_;
      *out++ = static_cast<float>(t_ - links_.ObservedStep(i, j));
    }
  }
}

}  // namespace auvhunt::sim
