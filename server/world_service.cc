#include "server/world_service.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <optional>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/short_text.h"
#include "common/status_macros.h"
#include "geometry/scenarios.h"
#include "learner/predictor_slot.h"
#include "learner/predictors.h"
#include "planning/path_planner.h"
#include "planning/planner_policy.h"
#include "proto/wire.h"
#include "server/grpc_status.h"
#include "server/guarded_call.h"
#include "sim/local_batched_env.h"
#include "sim/policy_names.h"
#include "sim/scripted_policy.h"
#include "sim/trajectory.h"

namespace auvhunt::server {
namespace {

absl::StatusOr<geometry::Layout> LayoutFromSource(const std::string& scenario,
                                                  const std::string& layout_json) {
  if (!scenario.empty()) {
    // A shipped name only: letters, digits, '-' and '_' (no path, and no
    // "NAME.json", which geometry::LoadScenario would read as a file).
    const bool plain =
        scenario.size() <= 128 && std::all_of(scenario.begin(), scenario.end(), [](char c) {
          return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
        });
    if (!plain) {
      return absl::InvalidArgumentError(absl::StrCat("scenario: \"", ShortText(scenario),
                                                     "\" is not a shipped scenario name (letters, "
                                                     "digits, - and _; ListScenarios names them)"));
    }
    auto layout = geometry::LoadScenario(scenario);
    if (!layout.ok() && layout.status().code() == absl::StatusCode::kNotFound) {
      return absl::NotFoundError(absl::StrCat("scenario: ", layout.status().message()));
    }
    return layout;
  }
  if (layout_json.empty()) {
    return absl::InvalidArgumentError("scenario or layout_json: one is required");
  }
  auto layout = geometry::ParseLayout(layout_json);
  if (!layout.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("layout_json: ", layout.status().message()));
  }
  if (layout->octomap) {
    return absl::InvalidArgumentError(
        "layout_json.octomap: server-side map files cannot be named by a remote client");
  }
  return layout;
}

// RESOURCE_EXHAUSTED when a reply of this world could exceed the send limit
// (`field` names what makes it so).
absl::Status CheckReplyFits(const HostedWorld& world, bool global_state, size_t limit,
                            const char* field) {
  // An expert's actions: 3 floats per hunter, packed.
  const size_t expert = world.has_expert() ? 16 + sizeof(float) * 3 * world.spec().num_hunters *
                                                      static_cast<size_t>(world.config().num_envs)
                                           : 0;
  const size_t bound =
      wire::StepReplyBytesBound(world.spec(), world.config().num_envs, global_state) + expert;
  if (bound <= limit) return absl::OkStatus();
  constexpr double kMiB = 1 << 20;
  return absl::ResourceExhaustedError(absl::StrFormat(
      "%s: a reply of %d envs%s can be %.2f MiB, over the server's send limit of %.2f MiB", field,
      world.config().num_envs, global_state ? " with global state" : "", bound / kMiB,
      limit / kMiB));
}

absl::Status CheckWorldId(const std::string& id) {
  if (id.empty()) return absl::InvalidArgumentError("world_id: required");
  return absl::OkStatus();
}

absl::StatusOr<geometry::Pose> PoseFromProto(const v1::Pose& p, const char* field) {
  for (double v : {p.x(), p.y(), p.z(), p.heading()}) {
    if (!std::isfinite(v))
      return absl::InvalidArgumentError(absl::StrCat(field, ": must be finite"));
  }
  return geometry::Pose{{p.x(), p.y(), p.z()}, p.heading()};
}

// Makes a world's expert once the world is hosted; null: no expert.
using ExpertMaker = std::function<std::unique_ptr<sim::Policy>(const HostedWorld&)>;

// The expert `name` names (config.expert), checked before any world is made:
// a scripted variant, or the OMPL planner hunters ("ompl-v1", "ompl-v2"; earlier "ompl") on one
// layout and at most kMaxPlannerExpertEnvs envs, each plan bounded by the
// planner's default iterations (what `run --policy ompl-v1` plans with; the
// same plans on any machine). INVALID_ARGUMENT / RESOURCE_EXHAUSTED naming
// config.expert.
absl::StatusOr<ExpertMaker> ExpertOf(const std::string& given,
                                     const std::vector<geometry::Layout>& layouts,
                                     const sim::BatchConfig& config) {
  if (given.empty()) return ExpertMaker();
  const std::string name = sim::CanonicalPolicyName(given);
  if (sim::IsScriptedVariant(name)) {
    ASSIGN_OR_RETURN(const sim::ScriptedPolicyConfig variant,
                     sim::ScriptedVariant(name, layouts.front().capture));
    return ExpertMaker([variant](const HostedWorld& world) -> std::unique_ptr<sim::Policy> {
      return std::make_unique<sim::ScriptedPolicy>(world.spec(), variant);
    });
  }
  if (!planning::IsPlannerVariant(name)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "config.expert: \"", ShortText(given),
        "\" is not served (a scripted variant: scripted-v2, scripted-v1, scripted-fit, ...; or "
        "the planner hunters ompl-v2, ompl-v1; the earlier names scripted and ompl too)"));
  }
  if (layouts.size() != 1) {
    return absl::InvalidArgumentError(absl::StrCat("config.expert: the planner expert ", name,
                                                   " serves one layout, not a set of ",
                                                   layouts.size()));
  }
  if (config.num_envs > kMaxPlannerExpertEnvs) {
    return absl::ResourceExhaustedError(
        absl::StrCat("config.expert: the planner expert ", name, " plans for at most ",
                     kMaxPlannerExpertEnvs, " envs (config.num_envs is ", config.num_envs, ")"));
  }
  ASSIGN_OR_RETURN(const planning::PlannerPolicyConfig planner, planning::PlannerVariant(name));
  return ExpertMaker([planner](const HostedWorld& world) -> std::unique_ptr<sim::Policy> {
    return std::make_unique<planning::PlannerPolicy>(world.spec(), *world.world(), planner);
  });
}

// The predictor slot `name` names (config.predictor), checked before any
// world is made: "" and "hold" serve the world's own observations (null);
// the hand-written predictors are served; the learned ones (ssig, mlp),
// whose models live in checkpoints, are INVALID_ARGUMENT naming
// config.predictor.
absl::StatusOr<std::string> PredictorOf(const std::string& name) {
  if (name.empty() || name == "hold") return std::string();
  const std::string served = absl::StrJoin(learner::PredictorNames(), ", ");
  if (learner::PredictorSlot::IsLearned(name)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "config.predictor: ", name,
        " is a learned predictor whose model lives in a training checkpoint; a world serves ",
        served));
  }
  if (!learner::MakePredictor(name).ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("config.predictor: \"", ShortText(name), "\" is not served (", served, ")"));
  }
  return name;
}
}  // namespace

grpc::Status WorldServiceImpl::ListScenarios(grpc::ServerContext* context,
                                             const v1::ListScenariosRequest*,
                                             v1::ListScenariosResponse* response) {
  return GuardedCall("ListScenarios", options_.tokens, *context,
                     [&](const std::string&) -> absl::Status {
                       for (const auto& name : geometry::ListScenarios()) {
                         auto layout = geometry::LoadScenario(name);
                         if (!layout.ok()) continue;
                         auto* s = response->add_scenarios();
                         s->set_name(name);
                         s->set_num_hunters(static_cast<int>(layout->hunters.size()));
                         s->set_num_obstacles(static_cast<int>(layout->obstacles.size()));
                         s->set_layout_json(geometry::LayoutToJson(*layout));
                       }
                       return absl::OkStatus();
                     });
}

grpc::Status WorldServiceImpl::ValidateLayout(grpc::ServerContext* context,
                                              const v1::ValidateLayoutRequest* request,
                                              v1::ValidateLayoutResponse* response) {
  return GuardedCall("ValidateLayout", options_.tokens, *context,
                     [&](const std::string&) -> absl::Status {
                       if (request->layout_json().empty())
                         return absl::InvalidArgumentError("layout_json: required");
                       auto layout = geometry::ParseLayout(request->layout_json());
                       if (!layout.ok()) {
                         response->set_valid(false);
                         response->set_error(std::string(layout.status().message()));
                         return absl::OkStatus();
                       }
                       if (layout->octomap) {
                         response->set_valid(false);
                         response->set_error("octomap: map files are not accepted over the wire");
                         return absl::OkStatus();
                       }
                       response->set_valid(true);
                       response->set_normalized_json(geometry::LayoutToJson(*layout));
                       return absl::OkStatus();
                     });
}

grpc::Status WorldServiceImpl::CreateWorld(grpc::ServerContext* context,
                                           const v1::CreateWorldRequest* request,
                                           v1::CreateWorldResponse* response) {
  return GuardedCall(
      "CreateWorld", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        std::vector<geometry::Layout> layouts;
        if (geometry::IsGeneratedSetName(request->scenario())) {
          ASSIGN_OR_RETURN(layouts, geometry::LoadLayoutSet(request->scenario()));
        } else {
          ASSIGN_OR_RETURN(geometry::Layout layout,
                           LayoutFromSource(request->scenario(), request->layout_json()));
          layouts.push_back(std::move(layout));
        }
        sim::BatchConfig config;
        for (auto& layout : layouts) {
          ASSIGN_OR_RETURN(config, wire::ConfigFromProto(request->config(), &layout));
        }
        geometry::SonarBackend backend = geometry::SonarBackend::kAuto;
        if (!geometry::ParseSonarBackend(request->config().backend(), &backend)) {
          return absl::InvalidArgumentError(absl::StrCat("config.backend: unknown \"",
                                                         request->config().backend(),
                                                         "\" (auto, exact, octree, bullet)"));
        }
        // The expert, checked before any world is made.
        ASSIGN_OR_RETURN(const ExpertMaker expert,
                         ExpertOf(request->config().expert(), layouts, config));
        ASSIGN_OR_RETURN(const std::string predictor, PredictorOf(request->config().predictor()));
        ASSIGN_OR_RETURN(auto hosted, registry_->Create(layouts, config, owner, backend));
        if (expert) hosted->SetExpert(expert(*hosted));
        if (!predictor.empty()) {
          auto slot = learner::PredictorSlot::Create(hosted->spec(), config.num_envs, predictor);
          if (!slot.ok()) {
            registry_->Destroy(hosted->id(), owner).IgnoreError();
            return absl::InvalidArgumentError(
                absl::StrCat("config.predictor: ", slot.status().message()));
          }
          hosted->SetPredictorSlot(*std::move(slot));
        }
        if (absl::Status fits =
                CheckReplyFits(*hosted, false, options_.max_reply_bytes, "config.num_envs");
            !fits.ok()) {
          registry_->Destroy(hosted->id(), owner).IgnoreError();
          return fits;
        }
        // A call that ended while its world was built cannot tell anyone the id:
        // keep no world for it (it would hold a slot until the TTL).
        if (context->IsCancelled() || std::chrono::system_clock::now() > context->deadline()) {
          registry_->Destroy(hosted->id(), owner).IgnoreError();
          return absl::DeadlineExceededError(
              "deadline: the call ended before its world was built; no world is kept");
        }
        if (options_.reply_after_deadline &&
            context->deadline() != std::chrono::system_clock::time_point::max()) {
          std::this_thread::sleep_until(context->deadline() + std::chrono::milliseconds(100));
        }
        // Past here, a deadline that passes leaves the world unclaimed: it is
        // destroyed RegistryLimits.unclaimed_ttl_s after its creation.
        response->set_world_id(hosted->id());
        response->set_geometry_bytes(hosted->world()->memory_bytes());
        response->set_expert(sim::CanonicalPolicyName(request->config().expert()));
        response->set_predictor(predictor);
        wire::ToProto(hosted->spec(), config.num_envs, geometry::LayoutToJson(layouts.front()),
                      response->mutable_spec());
        return absl::OkStatus();
      });
}

grpc::Status WorldServiceImpl::GetSpec(grpc::ServerContext* context,
                                       const v1::GetSpecRequest* request,
                                       v1::GetSpecResponse* response) {
  return GuardedCall(
      "GetSpec", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        RETURN_IF_ERROR(CheckWorldId(request->world_id()));
        ASSIGN_OR_RETURN(auto hosted, registry_->Get(request->world_id(), owner));
        wire::ToProto(hosted->spec(), hosted->config().num_envs,
                      geometry::LayoutToJson(hosted->layout()), response->mutable_spec());
        return absl::OkStatus();
      });
}

grpc::Status WorldServiceImpl::Reset(grpc::ServerContext* context, const v1::ResetRequest* request,
                                     v1::StepResponse* response) {
  return GuardedCall(
      "Reset", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        RETURN_IF_ERROR(CheckWorldId(request->world_id()));
        ASSIGN_OR_RETURN(auto hosted, registry_->Get(request->world_id(), owner));
        RETURN_IF_ERROR(CheckReplyFits(*hosted, request->want_global_state(),
                                       options_.max_reply_bytes, "want_global_state"));
        sim::BatchStep step;
        const std::vector<int> envs(request->envs().begin(), request->envs().end());
        const std::vector<int64_t> numbers(request->episodes().begin(), request->episodes().end());
        std::vector<float> expert;
        RETURN_IF_ERROR(hosted->Reset(envs, numbers, &step, &expert));
        wire::ToProto(step, hosted->spec(), request->want_global_state(), response);
        response->mutable_expert_action()->Add(expert.begin(), expert.end());
        return absl::OkStatus();
      });
}

namespace {

absl::Status StepHosted(WorldRegistry* registry, size_t max_reply_bytes, const std::string& owner,
                        const v1::StepRequest& request, v1::StepResponse* response) {
  RETURN_IF_ERROR(CheckWorldId(request.world_id()));
  ASSIGN_OR_RETURN(auto hosted, registry->Get(request.world_id(), owner));
  RETURN_IF_ERROR(
      CheckReplyFits(*hosted, request.want_global_state(), max_reply_bytes, "want_global_state"));
  const std::vector<float> actions(request.actions().begin(), request.actions().end());
  return hosted->Step(actions, !request.no_auto_reset(),
                      [&](const sim::BatchStep& step, const std::vector<float>& expert) {
                        wire::ToProto(step, hosted->spec(), request.want_global_state(), response);
                        response->mutable_expert_action()->Add(expert.begin(), expert.end());
                      });
}

}  // namespace

grpc::Status WorldServiceImpl::Step(grpc::ServerContext* context, const v1::StepRequest* request,
                                    v1::StepResponse* response) {
  return GuardedCall(
      "Step", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        return StepHosted(registry_, options_.max_reply_bytes, owner, *request, response);
      });
}

namespace {

// One StepStream call: reads raw messages so that one which is not a
// StepRequest ends the stream with INVALID_ARGUMENT (a typed stream drops
// it and ends OK), steps each request and writes its reply, in order. A bad
// request ends the stream with its error; nothing changed.
class StepStreamReactor final : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  StepStreamReactor(WorldRegistry* registry, size_t max_reply_bytes, std::string owner)
      : registry_(registry), max_reply_bytes_(max_reply_bytes), owner_(std::move(owner)) {
    StartRead(&in_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client closed its side (or the call ended)
      Finish(grpc::Status::OK);
      return;
    }
    const grpc::Status status = Guarded("StepStream", [&]() -> absl::Status {
      v1::StepRequest request;
      if (!grpc::SerializationTraits<v1::StepRequest>::Deserialize(&in_, &request).ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat("request #", requests_, ": not a StepRequest (the bytes do not parse)"));
      }
      ++requests_;
      v1::StepResponse response;
      RETURN_IF_ERROR(StepHosted(registry_, max_reply_bytes_, owner_, request, &response));
      bool own_buffer = false;
      out_.Clear();  // the previous reply, written already
      if (!grpc::SerializationTraits<v1::StepResponse>::Serialize(response, &out_, &own_buffer)
               .ok()) {
        return absl::InternalError("StepStream: the reply does not serialize");
      }
      return absl::OkStatus();
    });
    if (!status.ok()) {
      Finish(status);
      return;
    }
    StartWrite(&out_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "StepStream: the client went away"));
      return;
    }
    StartRead(&in_);
  }

  void OnDone() override { delete this; }

 private:
  WorldRegistry* const registry_;
  const size_t max_reply_bytes_;
  const std::string owner_;
  int64_t requests_ = 0;
  grpc::ByteBuffer in_, out_;
};

// A stream refused before its first read (e.g. a missing token).
class RefusedStream final : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer> {
 public:
  explicit RefusedStream(const absl::Status& status) { Finish(ToGrpcStatus(status)); }
  void OnDone() override { delete this; }
};

}  // namespace

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* WorldServiceImpl::StepStream(
    grpc::CallbackServerContext* context) {
  absl::StatusOr<std::string> owner = options_.tokens.Caller(*context);
  if (!owner.ok()) return new RefusedStream(owner.status());
  return new StepStreamReactor(registry_, options_.max_reply_bytes, *std::move(owner));
}

grpc::Status WorldServiceImpl::GetTrajectory(grpc::ServerContext* context,
                                             const v1::GetTrajectoryRequest* request,
                                             v1::GetTrajectoryResponse* response) {
  return GuardedCall(
      "GetTrajectory", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        RETURN_IF_ERROR(CheckWorldId(request->world_id()));
        ASSIGN_OR_RETURN(auto hosted, registry_->Get(request->world_id(), owner));
        ASSIGN_OR_RETURN(const sim::RecordedEpisode rec, hosted->Recorded(request->index()));
        wire::ToProto(rec.summary, response->mutable_summary());
        response->set_trajectory_json(sim::TrajectoryToJson(
            rec.world ? rec.world->layout() : hosted->layout(), rec, hosted->config().episode));
        return absl::OkStatus();
      });
}

grpc::Status WorldServiceImpl::DestroyWorld(grpc::ServerContext* context,
                                            const v1::DestroyWorldRequest* request,
                                            v1::DestroyWorldResponse*) {
  return GuardedCall("DestroyWorld", options_.tokens, *context,
                     [&](const std::string& owner) -> absl::Status {
                       RETURN_IF_ERROR(CheckWorldId(request->world_id()));
                       return registry_->Destroy(request->world_id(), owner);
                     });
}

namespace {

absl::StatusOr<std::shared_ptr<const geometry::World>> GeometryOf(WorldRegistry* registry,
                                                                  const v1::GeometrySource& source,
                                                                  const std::string& owner) {
  switch (source.source_case()) {
    case v1::GeometrySource::kWorldId: {
      ASSIGN_OR_RETURN(auto hosted, registry->Get(source.world_id(), owner));
      return hosted->world();
    }
    case v1::GeometrySource::kScenario:
    case v1::GeometrySource::kLayoutJson: {
      ASSIGN_OR_RETURN(geometry::Layout layout,
                       LayoutFromSource(source.scenario(), source.layout_json()));
      return registry->SharedWorld(layout);
    }
    default:
      return absl::InvalidArgumentError(
          "geometry: one of scenario, layout_json, world_id is required");
  }
}

// A query's time (s since an episode began, where moving obstacles are).
absl::StatusOr<double> QueryTime(double t, const char* field) {
  if (!(t >= 0.0 && t <= 1e7)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": must be in [0, 1e7] s"));
  }
  return t;
}

}  // namespace

grpc::Status WorldServiceImpl::CastSonar(grpc::ServerContext* context,
                                         const v1::CastSonarRequest* request,
                                         v1::CastSonarResponse* response) {
  return GuardedCall(
      "CastSonar", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        ASSIGN_OR_RETURN(auto world, GeometryOf(registry_, request->geometry(), owner));
        ASSIGN_OR_RETURN(geometry::Pose pose, PoseFromProto(request->pose(), "pose"));
        geometry::SonarBackend backend = geometry::SonarBackend::kAuto;
        if (!geometry::ParseSonarBackend(request->backend(), &backend)) {
          return absl::InvalidArgumentError(absl::StrCat("backend: unknown \"", request->backend(),
                                                         "\" (auto, exact, octree, bullet)"));
        }
        if (backend == geometry::SonarBackend::kOctree && !world->has_octree()) {
          return absl::ResourceExhaustedError(
              "backend: octree: this world has no octree (its obstacles' surfaces are over "
              "the octree budget); use exact or bullet");
        }
        ASSIGN_OR_RETURN(const double time_s, QueryTime(request->time_s(), "time_s"));
        const geometry::SonarReading reading = world->CastSonar(pose, backend, time_s);
        for (const auto& z : reading.zones) {
          auto* out = response->add_zones();
          out->set_bearing(z.bearing);
          out->set_distance(z.distance);
          out->set_hit(z.hit);
        }
        response->set_nearest(reading.nearest);
        return absl::OkStatus();
      });
}

grpc::Status WorldServiceImpl::CheckMotion(grpc::ServerContext* context,
                                           const v1::CheckMotionRequest* request,
                                           v1::CheckMotionResponse* response) {
  return GuardedCall(
      "CheckMotion", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        ASSIGN_OR_RETURN(auto world, GeometryOf(registry_, request->geometry(), owner));
        ASSIGN_OR_RETURN(geometry::Pose from, PoseFromProto(request->from(), "from"));
        ASSIGN_OR_RETURN(geometry::Pose to, PoseFromProto(request->to(), "to"));
        if ((to.position - from.position).norm() > 1000.0) {
          return absl::InvalidArgumentError("to: motion longer than 1000 m");
        }
        ASSIGN_OR_RETURN(const double t0, QueryTime(request->from_time_s(), "from_time_s"));
        ASSIGN_OR_RETURN(const double t1, QueryTime(request->to_time_s(), "to_time_s"));
        if (std::abs(t1 - t0) > 1000.0) {
          return absl::InvalidArgumentError("to_time_s: more than 1000 s after from_time_s");
        }
        const geometry::MotionCheck check = world->CheckMotion(from, to, t0, t1);
        response->set_collides(check.collides);
        response->set_first_contact(check.first_contact);
        response->set_clearance_from(world->Clearance(from, 1000.0, t0));
        response->set_clearance_to(world->Clearance(to, 1000.0, t1));
        return absl::OkStatus();
      });
}

grpc::Status WorldServiceImpl::PlanPath(grpc::ServerContext* context,
                                        const v1::PlanPathRequest* request,
                                        v1::PlanPathResponse* response) {
  return GuardedCall(
      "PlanPath", options_.tokens, *context, [&](const std::string& owner) -> absl::Status {
        ASSIGN_OR_RETURN(auto world, GeometryOf(registry_, request->geometry(), owner));
        ASSIGN_OR_RETURN(geometry::Pose start, PoseFromProto(request->start(), "start"));
        ASSIGN_OR_RETURN(geometry::Pose goal, PoseFromProto(request->goal(), "goal"));
        planning::PlanRequest plan;
        plan.start = start.position;
        plan.goal = goal.position;
        if (!request->planner().empty()) {
          ASSIGN_OR_RETURN(plan.planner, planning::ParsePlannerType(request->planner()));
        }
        if (!request->budget().empty()) {
          ASSIGN_OR_RETURN(plan.budget, planning::ParsePlanBudget(request->budget()));
        }
        const double budget = request->time_budget_s();
        // A wall-clock cap on the search: 10 s, time_budget_s under an iteration
        // budget, and the RPC deadline.
        double cap = 10.0;
        if (plan.budget == planning::PlanBudget::kWallClock) {
          if (!(budget > 0.0 && budget <= 10.0)) {
            return absl::InvalidArgumentError("time_budget_s: must be in (0, 10] s");
          }
          plan.time_budget_s = budget;
        } else {
          if (!(budget == 0.0 || (budget > 0.0 && budget <= 10.0))) {
            return absl::InvalidArgumentError(
                "time_budget_s: must be 0 or in (0, 10] s with budget \"iterations\"");
          }
          if (request->max_iterations() > 1000000) {
            return absl::InvalidArgumentError("max_iterations: must be at most 1000000");
          }
          if (request->max_iterations() != 0) {
            plan.max_iterations = static_cast<int>(request->max_iterations());
          }
          if (budget > 0.0) cap = budget;
        }
        const auto deadline = context->deadline();
        if (deadline != std::chrono::system_clock::time_point::max()) {
          const double left =
              std::chrono::duration<double>(deadline - std::chrono::system_clock::now()).count();
          if (left <= 0.0) return absl::DeadlineExceededError("PlanPath: deadline already passed");
          cap = std::min(cap, 0.8 * left);
        }
        plan.time_cap_s = cap;
        if (request->has_rrtstar_cost_factor()) {
          plan.rrtstar_cost_factor = request->rrtstar_cost_factor();
        }
        plan.seed = request->seed();
        planning::ValidityConfig validity;
        if (request->clearance() != 0.0) {
          if (!(request->clearance() > 0.0 && request->clearance() <= 100.0)) {
            return absl::InvalidArgumentError("clearance: must be in (0, 100] m");
          }
          validity.clearance_m = request->clearance();
        }
        planning::ValidityChecker checker(*world, validity);
        planning::PathPlanner planner(checker);
        ASSIGN_OR_RETURN(planning::PlanResult result, planner.Plan(plan));
        for (size_t i = 0; i < result.path.size(); ++i) {
          const geometry::Vec3& p = result.path[i];
          const size_t a = i + 1 < result.path.size() ? i : std::max<size_t>(i, 1) - 1;
          const size_t b = std::min(a + 1, result.path.size() - 1);
          const geometry::Vec3 d = result.path[b] - result.path[a];
          v1::Pose* out = response->add_path();
          out->set_x(p.x());
          out->set_y(p.y());
          out->set_z(p.z());
          out->set_heading(std::atan2(d.y(), d.x()));
        }
        response->set_length(result.length);
        response->set_plan_time_s(result.plan_time_s);
        response->set_direct(result.direct);
        response->set_iterations(static_cast<uint32_t>(result.iterations));
        static constexpr v1::PlanOutcome kOutcomes[] = {
            v1::PLAN_OUTCOME_EXACT, v1::PLAN_OUTCOME_APPROXIMATE, v1::PLAN_OUTCOME_TIMEOUT,
            v1::PLAN_OUTCOME_INVALID_START, v1::PLAN_OUTCOME_INVALID_GOAL};
        response->set_outcome(kOutcomes[static_cast<int>(result.outcome)]);
        return absl::OkStatus();
      });
}

}  // namespace auvhunt::server
