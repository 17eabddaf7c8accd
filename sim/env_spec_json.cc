#include "sim/env_spec_json.h"

#include <functional>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "common/json_difference.h"
#include "nlohmann/json.hpp"

namespace auvhunt::sim {
namespace {

using Json = nlohmann::ordered_json;

Json FieldsToJson(const std::vector<FieldSpec>& fields) {
  Json out = Json::array();
  for (const auto& f : fields) out.push_back({{"name", f.name}, {"low", f.low}, {"high", f.high}});
  return out;
}

std::vector<FieldSpec> FieldsFromJson(const Json& in) {
  std::vector<FieldSpec> out;
  for (const auto& f : in) {
    out.push_back(
        {f.at("name").get<std::string>(), f.at("low").get<float>(), f.at("high").get<float>()});
  }
  return out;
}

// Every VehicleParams field by name, for both directions.
void ForEachVehicleField(VehicleParams& v, const std::function<void(const char*, double&)>& f) {
  f("surge_mass", v.surge_mass);
  f("surge_lin_damp", v.surge_lin_damp);
  f("surge_quad_damp", v.surge_quad_damp);
  f("yaw_inertia", v.yaw_inertia);
  f("yaw_lin_damp", v.yaw_lin_damp);
  f("yaw_quad_damp", v.yaw_quad_damp);
  f("heave_mass", v.heave_mass);
  f("heave_lin_damp", v.heave_lin_damp);
  f("heave_quad_damp", v.heave_quad_damp);
  f("max_thrust_u", v.max_thrust_u);
  f("max_torque_r", v.max_torque_r);
  f("max_thrust_w", v.max_thrust_w);
  f("u_max", v.u_max);
  f("w_max", v.w_max);
  f("substep_s", v.substep_s);
}

Json Vec3ToJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d Vec3FromJson(const Json& j) {
  return Eigen::Vector3d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
}

Json EpisodeToJson(const EpisodeConfig& e) {
  Json vehicle = Json::object();
  VehicleParams v = e.vehicle;
  ForEachVehicleField(v, [&](const char* name, double& x) { vehicle[name] = x; });
  Json j = {{"delay",
             {{"latency", e.delay.latency},
              {"update_period", e.delay.update_period},
              {"warmup", e.delay.warmup == Warmup::kHold ? "hold" : "true"},
              {"loss_probability", e.delay.loss_probability},
              {"extra_latency_max", e.delay.extra_latency_max}}},
            {"reward", RewardPresetName(e.reward)},
            {"gamma", e.gamma},
            {"jitter", e.jitter},
            {"relative_bearing", e.relative_bearing},
            {"team_potential", e.team_potential},
            {"evader_velocity", e.evader_velocity},
            {"ring_progress", e.ring_progress},
            {"max_steps", e.max_steps},
            {"dt", e.dt},
            {"vehicle", vehicle}};
  // Written only when set, so the specs of runs made before the variant stay
  // byte for byte what they were.
  if (e.ring_gaps) j["ring_gaps"] = true;
  return j;
}

EpisodeConfig EpisodeFromJson(const Json& j) {
  EpisodeConfig e;
  const Json& d = j.at("delay");
  e.delay.latency = d.at("latency").get<int>();
  e.delay.update_period = d.at("update_period").get<int>();
  e.delay.warmup = d.at("warmup").get<std::string>() == "hold" ? Warmup::kHold : Warmup::kTrue;
  e.delay.loss_probability = d.at("loss_probability").get<double>();
  e.delay.extra_latency_max = d.at("extra_latency_max").get<int>();
  const absl::Status reward = ParseRewardPreset(j.at("reward").get<std::string>(), &e.reward);
  if (!reward.ok()) throw std::invalid_argument(std::string(reward.message()));
  e.gamma = j.at("gamma").get<double>();
  e.jitter = j.at("jitter").get<bool>();
  e.relative_bearing = j.at("relative_bearing").get<bool>();
  e.team_potential = j.value("team_potential", false);    // absent before reward `team`
  e.evader_velocity = j.value("evader_velocity", false);  // absent before the variant
  e.ring_progress = j.value("ring_progress", false);      // absent before the variant
  e.ring_gaps = j.value("ring_gaps", false);              // absent unless set
  e.max_steps = j.at("max_steps").get<int>();
  e.dt = j.at("dt").get<double>();
  const Json& vehicle = j.at("vehicle");
  ForEachVehicleField(e.vehicle,
                      [&](const char* name, double& x) { x = vehicle.at(name).get<double>(); });
  return e;
}

Json SpecToJsonValue(const EnvSpec& spec) {
  return {{"format", kEnvSpecFormat},
          {"num_hunters", spec.num_hunters},
          {"max_steps", spec.max_steps},
          {"observation", FieldsToJson(spec.observation)},
          {"action", FieldsToJson(spec.action)},
          {"global_state", FieldsToJson(spec.global_state)},
          {"episode", EpisodeToJson(spec.episode)},
          {"volume", {{"min", Vec3ToJson(spec.volume.min)}, {"max", Vec3ToJson(spec.volume.max)}}},
          {"sonar",
           {{"range_m", spec.sonar.range_m},
            {"half_fov_deg", spec.sonar.half_fov_deg},
            {"rays_per_zone", spec.sonar.rays_per_zone}}}};
}

}  // namespace

std::string SpecToJson(const EnvSpec& spec) { return SpecToJsonValue(spec).dump(); }

std::string EpisodeConfigToJson(const EpisodeConfig& episode) {
  return EpisodeToJson(episode).dump();
}

absl::StatusOr<EpisodeConfig> EpisodeConfigFromJson(const std::string& text) {
  try {
    return EpisodeFromJson(Json::parse(text));
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(e.what());
  }
}

absl::StatusOr<EnvSpec> SpecFromJson(const std::string& text) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("env_spec: not JSON: ", e.what()));
  }
  if (!j.is_object() || j.value("format", std::string()) != kEnvSpecFormat) {
    return absl::InvalidArgumentError(
        absl::StrCat("env_spec.format: expected \"", kEnvSpecFormat, "\""));
  }
  const char* field = "";
  try {
    EnvSpec spec;
    field = "num_hunters";
    spec.num_hunters = j.at(field).get<int>();
    field = "max_steps";
    spec.max_steps = j.at(field).get<int>();
    field = "observation";
    spec.observation = FieldsFromJson(j.at(field));
    field = "action";
    spec.action = FieldsFromJson(j.at(field));
    field = "global_state";
    spec.global_state = FieldsFromJson(j.at(field));
    field = "episode";
    spec.episode = EpisodeFromJson(j.at(field));
    field = "volume";
    spec.volume.min = Vec3FromJson(j.at(field).at("min"));
    spec.volume.max = Vec3FromJson(j.at(field).at("max"));
    field = "sonar";
    spec.sonar.range_m = j.at(field).at("range_m").get<double>();
    spec.sonar.half_fov_deg = j.at(field).at("half_fov_deg").get<double>();
    spec.sonar.rays_per_zone = j.at(field).at("rays_per_zone").get<int>();
    if (spec.num_hunters < 1 || spec.observation.empty()) {
      return absl::InvalidArgumentError("env_spec: needs hunters and observation fields");
    }
    return spec;
  } catch (const std::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("env_spec.", field, ": ", e.what()));
  }
}

std::string SpecDifference(const EnvSpec& there, const EnvSpec& here,
                           const std::vector<std::string>& ignored) {
  const Json a = SpecToJsonValue(there), b = SpecToJsonValue(here);
  const std::string first = JsonDifference(a, b, "", ignored);
  // Lists of fields of different lengths: the episode setting behind it,
  // when one differs, says more.
  if (first.find(" entries there but ") == std::string::npos) return first;
  const std::string cause = JsonDifference(a.at("episode"), b.at("episode"), "episode", ignored);
  return cause.empty() ? first : cause;
}

}  // namespace auvhunt::sim
