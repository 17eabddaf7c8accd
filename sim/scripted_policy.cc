#include "sim/scripted_policy.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/angles.h"
#include "sim/policy_names.h"
#include "sim/pursuit.h"

namespace auvhunt::sim {

namespace {

// The parts of "scripted-v2" that "scripted-v2-without-PART" turns back to
// the "scripted-v1" hunters' setting, in the order the header lists them.
constexpr const char* kV2Parts[] = {"early-close", "keep-closing", "steer",      "depth-lag",
                                    "balance",     "stagger",      "steer-first"};
constexpr const char kV2Without[] = "scripted-v2-without-";

ScriptedPolicyConfig ScriptedV2(const std::string& without) {
  const RingPursuitConfig old;
  ScriptedPolicyConfig config;
  RingPursuitConfig& p = config.pursuit;
  p = WithV2Closing(p);
  if (without == "early-close") p.ready_distance_m = old.ready_distance_m;
  if (without == "keep-closing") p.close_when_committed = old.close_when_committed;
  if (without == "steer") p.steer_offset_m = old.steer_offset_m;
  if (without == "depth-lag") p.closing_reach_m = old.closing_reach_m;
  if (without == "balance") p.balance_layers = old.balance_layers;
  if (without == "stagger") p.layer_stagger_m = old.layer_stagger_m;
  config.steer_before_pushes = without != "steer-first";
  return config;
}

// The PART of a "scripted-v2-without-PART" name, or "" for another name.
std::string V2PartRemoved(const std::string& name) {
  if (name.rfind(kV2Without, 0) != 0) return "";
  const std::string part = name.substr(sizeof(kV2Without) - 1);
  for (const char* known : kV2Parts) {
    if (part == known) return part;
  }
  return "";
}

}  // namespace

std::vector<ScriptedVariantInfo> ScriptedVariants() {
  std::vector<ScriptedVariantInfo> v = {
      {"scripted-v2",
       "the best hunters here: closes early, steers the evader inwards, rounds obstacles first"},
      {"scripted-v1",
       "the first scripted hunters, the reference of the paper's setting; earlier name: "
       "scripted"}};
  for (const char* part : kV2Parts) {
    v.push_back({absl::StrCat(kV2Without, part), absl::StrCat("scripted-v2 without ", part)});
  }
  v.push_back({"scripted-fit", "scripted-v1 with its ring sized to the capture radius"});
  v.push_back({"scripted-reactive", "memory ablation: only this step's sonar hits"});
  v.push_back({"scripted-nomotion", "memory ablation: reactive, no evader motion estimate"});
  v.push_back({"scripted-noprogress", "memory ablation: reactive, ring progress from fits"});
  v.push_back({"scripted-memoryless", "memory ablation: all three"});
  return v;
}

bool IsScriptedVariant(const std::string& name) {
  const std::string canonical = CanonicalPolicyName(name);
  for (const ScriptedVariantInfo& v : ScriptedVariants()) {
    if (v.name == canonical) return true;
  }
  return false;
}

absl::StatusOr<ScriptedPolicyConfig> ScriptedVariant(const std::string& given,
                                                     const geometry::CaptureSpec& capture) {
  const std::string name = CanonicalPolicyName(given);
  ScriptedPolicyConfig config;
  if (name == "scripted-v1") return config;
  if (name == "scripted-v2") return ScriptedV2("");
  if (const std::string part = V2PartRemoved(name); !part.empty()) return ScriptedV2(part);
  if (name == "scripted-reactive" || name == "scripted-nomotion" || name == "scripted-noprogress" ||
      name == "scripted-memoryless") {
    config.max_obstacle_hits = 0;
    config.forget_motion = name == "scripted-nomotion" || name == "scripted-memoryless";
    config.fit_progress = name == "scripted-noprogress" || name == "scripted-memoryless";
    return config;
  }
  if (name != "scripted-fit") {
    std::vector<std::string> names;
    for (const ScriptedVariantInfo& v : ScriptedVariants()) names.push_back(v.name);
    return absl::InvalidArgumentError(absl::StrCat("--policy: unknown scripted variant \"", given,
                                                   "\" (", absl::StrJoin(names, ", "), ")"));
  }
  RingPursuitConfig& p = config.pursuit;
  const double slot = std::hypot(p.capture_radius_m, p.capture_layer_m);
  const double scale = std::min(1.0, 0.85 * capture.radius_m / slot);
  p.capture_radius_m *= scale;
  p.capture_layer_m *= scale;
  return config;
}

ScriptedPolicy::ScriptedPolicy(const EnvSpec& spec, const ScriptedPolicyConfig& config)
    : spec_(spec), config_(config), codec_(spec), pursuit_(config.pursuit, spec) {}

void ScriptedPolicy::RememberObstacles(const View& view, HunterMemory* memory) const {
  std::vector<Vec3>& hits = memory->obstacle_hits;
  if (config_.max_obstacle_hits == 0) hits.clear();  // this step's hits only
  for (int z = 0; z < geometry::kSonarZones; ++z) {
    if (!pursuit_.SonarHit(view, z)) continue;
    const double d = view.sonar_distance[z];
    const double a = view.heading + view.sonar_bearing[z];
    const Vec3 hit = Flat(view.self) + d * Vec3(std::cos(a), std::sin(a), 0.0);
    bool known = false;
    for (const auto& old : hits) known |= (old - hit).squaredNorm() < 1.0;
    if (!known) hits.push_back(hit);
  }
  const size_t cap = static_cast<size_t>(config_.max_obstacle_hits);
  if (cap > 0 && hits.size() > cap) hits.erase(hits.begin(), hits.end() - cap);
}

Vec3 ScriptedPolicy::SteerClear(const View& view, HunterMemory* memory, const Vec3& desired) const {
  const double speed = std::hypot(desired.x(), desired.y());
  if (speed < 1e-6 || memory->obstacle_hits.empty()) return desired;
  const Vec3 self = Flat(view.self);
  const double base = std::atan2(desired.y(), desired.x());
  const double reach = config_.clear_lookahead_m;
  const double c2 = config_.clearance_m * config_.clearance_m;
  auto clear = [&](double angle) {
    const Vec3 dir(std::cos(angle), std::sin(angle), 0.0);
    for (const auto& hit : memory->obstacle_hits) {
      const Vec3 rel = hit - self;
      const double t = std::clamp(rel.dot(dir), 0.0, reach);
      if ((rel - t * dir).squaredNorm() < c2) return false;
    }
    return true;
  };
  if (clear(base)) {
    memory->detour_side = 0;
    return desired;
  }
  // Least turn that clears, searched on the side taken last time first.
  const int first = memory->detour_side != 0 ? memory->detour_side : 1;
  const double step = DegToRad(10.0);
  for (int k = 1; k <= 18; ++k) {
    for (int side : {first, -first}) {
      const double angle = base + side * k * step;
      if (!clear(angle)) continue;
      memory->detour_side = side;
      return Vec3(speed * std::cos(angle), speed * std::sin(angle), desired.z());
    }
  }
  return Vec3(0.0, 0.0, desired.z());  // boxed in: stop and let the sonar push
}

void ScriptedPolicy::ActHunter(const View& view, int hunter, HunterMemory* memory,
                               float* action) const {
  const RingPursuitConfig& ring = config_.pursuit;
  const Vec3& e = view.evader;
  if (config_.forget_motion) {
    memory->motion = MotionTracker{};  // no velocity, no current from earlier steps
    memory->detour_side = 0;
  }
  memory->motion.Update(view, config_.drift_smoothing);
  const Vec3& ve = memory->motion.evader_velocity;
  const RingTeam team = pursuit_.Arrange(view);
  double& progress = memory->progress;
  if (config_.fit_progress) {
    // The ring the team fits best now, on a 0.05 grid.
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= 20; ++k) {
      const double p = 0.05 * k;
      const double worst = pursuit_.MeasureOffSlots(team, e, p).worst;
      if (worst < best) {
        best = worst;
        progress = p;
      }
    }
  }
  // How far each hunter (as last heard of) is off its slot; the worst one is
  // the laggard.
  const OffSlots off = pursuit_.MeasureOffSlots(team, e, progress);

  // When one hunter is far off its slot and the rest are in place, herd the
  // evader towards it: the ring moves away from that hunter, so the evader
  // perceives the hunters opposite and flees towards it.
  Vec3 centre = e;
  double herd = 0.0;  // how hard the evader is being herded, [0, 1]
  const Vec3 lag = Flat(e - *team.team[team.ring.order[off.laggard]]);
  if (progress == 0.0 && off.worst > config_.herd_distance_m && off.second < config_.herd_rest_m &&
      lag.norm() > 1e-6) {
    herd = std::min(
        1.0, config_.herd_gain * (off.worst - config_.herd_distance_m) / config_.herd_offset_m);
    centre += herd * config_.herd_offset_m * lag.normalized();
  }
  // Close the ring while every hunter holds its slot; open it again while
  // some hunter is off it, unless the team is already committed.
  progress = pursuit_.StepProgress(progress, off.worst);
  centre += pursuit_.Centre(e, progress) - e;  // the steering offset while the ring closes
  const double gather_layer =
      ring.gather_layer_m + herd * (config_.herd_layer_m - ring.gather_layer_m);
  const Vec3 slot = pursuit_.ShapeSlot(
      view, team, hunter, centre, progress,
      pursuit_.Slot(team, centre, team.my_rank, team.my_layer, progress, gather_layer));

  // Off its slot while the ring is open, the hunter keeps out of the
  // evader's perception on the way.
  const double holdoff = pursuit_.Holdoff(view, progress, slot);
  Vec3 desired = pursuit_.TrackSlot(view, ve, slot, holdoff);
  RememberObstacles(view, memory);
  if (config_.steer_before_pushes) {
    // Round the remembered obstacles first, then add the pushes: a slot behind
    // an obstacle's face then does not hold the hunter still against it.
    desired = pursuit_.AddPushes(view, SteerClear(view, memory, desired));
  } else {
    desired = SteerClear(view, memory, pursuit_.AddPushes(view, desired));
  }
  desired -= memory->motion.drift;  // the command is relative to the water
  pursuit_.ToAction(view, desired, action);
}

double ScriptedPolicy::progress(int env, int hunter) const {
  const size_t slot = static_cast<size_t>(env) * spec_.num_hunters + hunter;
  return slot < memory_.size() ? memory_[slot].progress : 0.0;
}

void ScriptedPolicy::Act(const BatchStep& step, std::vector<float>* actions) {
  const int n = static_cast<int>(step.episode.size());
  const int h = spec_.num_hunters;
  const int d = spec_.observation_size();
  actions->assign(static_cast<size_t>(n) * h * 3, 0.0f);
  episode_.resize(n, -1);
  memory_.resize(static_cast<size_t>(n) * h);
  for (int k = 0; k < n; ++k) {
    if (episode_[k] != step.episode[k]) {
      episode_[k] = step.episode[k];
      std::fill_n(memory_.begin() + static_cast<size_t>(k) * h, h, HunterMemory{});
    }
    const float* env_obs = step.observation.data() + static_cast<size_t>(k) * h * d;
    for (int i = 0; i < h; ++i) {
      const size_t slot = static_cast<size_t>(k) * h + i;
      ActHunter(codec_.Decode(env_obs + i * d), i, &memory_[slot], actions->data() + slot * 3);
    }
  }
}

}  // namespace auvhunt::sim
