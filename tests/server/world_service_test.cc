// End-to-end tests of the world service over real gRPC on loopback: a real
// auvhunt-world process per test suite.
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <thread>

#include "auvhunt/v1/world.grpc.pb.h"
#include "geometry/scenarios.h"
#include "geometry/world.h"
#include "learner/predictor_slot.h"
#include "planning/planner_policy.h"
#include "proto/wire.h"
#include "sim/local_batched_env.h"
#include "sim/scripted_policy.h"
#include "tests/server/server_process.h"
#include "tests/server/slab_layout.h"

namespace auvhunt {
namespace {

using testing::ServerProcess;

class WorldServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new ServerProcess(0, {"--max-worlds", "20", "--max-envs", "64"});
    ASSERT_GT(server_->port(), 0) << "could not start " << testing::WorldBinary();
  }
  static void TearDownTestSuite() {
    EXPECT_EQ(server_->Stop(), 0) << "graceful shutdown on SIGTERM";
    delete server_;
  }
  void SetUp() override {
    channel_ = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
    stub_ = v1::WorldService::NewStub(channel_);
  }
  std::string CreateTrainingWorld(int num_envs, uint64_t seed = 0) {
    v1::CreateWorldRequest request;
    request.set_scenario("training");
    request.mutable_config()->set_num_envs(num_envs);
    request.mutable_config()->set_seed(seed);
    v1::CreateWorldResponse response;
    grpc::ClientContext context;
    const grpc::Status s = stub_->CreateWorld(&context, request, &response);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return response.world_id();
  }
  grpc::Status DestroyWorld(const std::string& id) {
    v1::DestroyWorldRequest request;
    request.set_world_id(id);
    v1::DestroyWorldResponse response;
    grpc::ClientContext context;
    return stub_->DestroyWorld(&context, request, &response);
  }
  grpc::Status Reset(const std::string& id, v1::StepResponse* response) {
    v1::ResetRequest request;
    request.set_world_id(id);
    grpc::ClientContext context;
    return stub_->Reset(&context, request, response);
  }

  /// What ExpectServedExpertActsAs leaves: the world it created, the episodes
  /// that ended while it stepped, and the in-process expert it compared with.
  struct ServedExpertRun {
    std::string world_id;
    int ended = 0;
    std::unique_ptr<sim::Policy> expert;
  };
  /// Makes the in-process copy of a served expert for a world's spec.
  using ExpertFactory = std::function<std::unique_ptr<sim::Policy>(
      const sim::EnvSpec&, const geometry::World&, const geometry::Layout&)>;

  /// Creates the world of `create` (an expert served with it) and steps it
  /// `steps` times with the actions it returns, beside in-process episodes of
  /// the same config driven by `make_expert`'s policy: the served actions are
  /// that policy's at every step, through the auto-resets.
  void ExpectServedExpertActsAs(const v1::CreateWorldRequest& create,
                                const ExpertFactory& make_expert, int steps, ServedExpertRun* run) {
    v1::CreateWorldResponse created;
    {
      grpc::ClientContext c;
      const grpc::Status s = stub_->CreateWorld(&c, create, &created);
      ASSERT_TRUE(s.ok()) << s.error_message();
    }
    run->world_id = created.world_id();
    auto layout = *geometry::LoadScenario(create.scenario());
    auto config = wire::ConfigFromProto(create.config(), &layout);
    ASSERT_TRUE(config.ok()) << config.status();
    auto world = *geometry::World::Build(layout);
    auto local = *sim::LocalBatchedEnv::Create(world, *config);
    run->expert = make_expert(local->spec(), *world, layout);
    sim::BatchStep step;
    ASSERT_TRUE(local->Reset(&step).ok());
    std::vector<float> want;
    run->expert->Act(step, &want);
    v1::StepResponse reply;
    ASSERT_TRUE(Reset(run->world_id, &reply).ok());
    ASSERT_EQ(reply.expert_action_size(), static_cast<int>(want.size()));
    for (int t = 0; t < steps; ++t) {
      ASSERT_EQ(std::vector<float>(reply.expert_action().begin(), reply.expert_action().end()),
                want)
          << "step " << t;
      grpc::ClientContext c;
      v1::StepRequest r;
      r.set_world_id(run->world_id);
      r.mutable_actions()->Add(reply.expert_action().begin(), reply.expert_action().end());
      ASSERT_TRUE(stub_->Step(&c, r, &reply).ok());
      ASSERT_TRUE(local->Step(want, &step).ok());
      run->expert->Act(step, &want);
      run->ended += reply.ended_size();
    }
  }

  static ServerProcess* server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::WorldService::Stub> stub_;
};

ServerProcess* WorldServiceTest::server_ = nullptr;

TEST_F(WorldServiceTest, HealthIsServing) {
  // grpc.health.v1.Health/Check through the generic stub (no generated code).
  grpc::GenericStub generic(channel_);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  // HealthCheckRequest{service: ""} is an empty message.
  grpc::ByteBuffer request, response;
  grpc::Slice empty("");
  request = grpc::ByteBuffer(&empty, 1);
  grpc::Status status;
  std::atomic<bool> done{false};
  generic.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                    &response, [&](grpc::Status s) {
                      status = s;
                      done = true;
                    });
  while (!done) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(status.ok()) << status.error_message();
  std::vector<grpc::Slice> slices;
  ASSERT_TRUE(response.Dump(&slices).ok());
  std::string bytes;
  for (const auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  // HealthCheckResponse{status: SERVING (1)} encodes as field 1 varint 1.
  EXPECT_EQ(bytes, std::string("\x08\x01", 2));
}

TEST_F(WorldServiceTest, ListsScenariosAndValidatesLayouts) {
  v1::ListScenariosResponse list;
  grpc::ClientContext c1;
  ASSERT_TRUE(stub_->ListScenarios(&c1, v1::ListScenariosRequest(), &list).ok());
  std::vector<std::string> names;
  for (const auto& s : list.scenarios()) names.push_back(s.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "test-a-current"), names.end());

  v1::ValidateLayoutRequest bad;
  bad.set_layout_json(R"({"hunters": [[1,1,1]], "evader": {"start": [5,5,5], "goal": [5,600,5]},
                          "obstacles": [{"rect": [100, 100, -3, 0.5]}]})");
  v1::ValidateLayoutResponse verdict;
  grpc::ClientContext c2;
  ASSERT_TRUE(stub_->ValidateLayout(&c2, bad, &verdict).ok());
  EXPECT_FALSE(verdict.valid());
  EXPECT_NE(verdict.error().find("obstacles[0].rect[2]"), std::string::npos) << verdict.error();
}

// A request that must fail with `code` and a message holding `message`.
struct BadRequest {
  const char* what;
  std::function<grpc::Status(v1::WorldService::Stub*)> call;
  grpc::StatusCode code;
  const char* message;
};

void ExpectRefused(v1::WorldService::Stub* stub, const std::vector<BadRequest>& cases) {
  for (const BadRequest& c : cases) {
    const grpc::Status s = c.call(stub);
    EXPECT_EQ(s.error_code(), c.code) << c.what << ": " << s.error_message();
    EXPECT_NE(s.error_message().find(c.message), std::string::npos)
        << c.what << ": " << s.error_message();
  }
}

// A CreateWorld call with the request `fill` makes.
std::function<grpc::Status(v1::WorldService::Stub*)> CreateWith(
    std::function<void(v1::CreateWorldRequest*)> fill) {
  return [=](v1::WorldService::Stub* stub) {
    v1::CreateWorldRequest r;
    fill(&r);
    v1::CreateWorldResponse out;
    grpc::ClientContext c;
    return stub->CreateWorld(&c, r, &out);
  };
}

// Bad requests to a world: each fails with a message naming the field and
// leaves the world as it was.
TEST_F(WorldServiceTest, BadWorldRequestsGetClearErrorsAndChangeNothing) {
  const std::string id = CreateTrainingWorld(2);
  v1::StepResponse first;
  ASSERT_TRUE(Reset(id, &first).ok());
  const int per_world = 2 * 6 * 3;
  auto step_with = [id](std::vector<float> actions, std::string world = "") {
    return [=](v1::WorldService::Stub* stub) {
      v1::StepRequest r;
      r.set_world_id(world.empty() ? id : world);
      r.mutable_actions()->Add(actions.begin(), actions.end());
      v1::StepResponse out;
      grpc::ClientContext c;
      return stub->Step(&c, r, &out);
    };
  };
  std::vector<float> nan_actions(per_world, 0.0f);
  nan_actions[7] = std::nanf("");
  std::vector<float> inf_actions(per_world, 0.0f);
  inf_actions[per_world - 1] = INFINITY;
  const std::vector<BadRequest> cases = {
      {"unknown world", step_with(std::vector<float>(per_world, 0.f), "w999999"),
       grpc::StatusCode::NOT_FOUND, "world_id"},
      {"empty world id",
       [](v1::WorldService::Stub* stub) {
         v1::StepRequest r;
         v1::StepResponse out;
         grpc::ClientContext c;
         return stub->Step(&c, r, &out);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "world_id: required"},
      {"too few actions", step_with(std::vector<float>(5, 0.f)), grpc::StatusCode::INVALID_ARGUMENT,
       "actions: expected 36 numbers"},
      {"NaN action", step_with(nan_actions), grpc::StatusCode::INVALID_ARGUMENT,
       "actions[0][2][1]"},
      {"Inf action", step_with(inf_actions), grpc::StatusCode::INVALID_ARGUMENT,
       "actions[1][5][2]"},
      {"reset env out of range",
       [id](v1::WorldService::Stub* stub) {
         v1::ResetRequest r;
         r.set_world_id(id);
         r.add_envs(2);
         v1::StepResponse out;
         grpc::ClientContext c;
         return stub->Reset(&c, r, &out);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "envs[0]: index 2 out of range"},
      {"episodes without matching envs",
       [id](v1::WorldService::Stub* stub) {
         v1::ResetRequest r;
         r.set_world_id(id);
         r.add_envs(0);
         r.add_episodes(3);
         r.add_episodes(4);
         v1::StepResponse out;
         grpc::ClientContext c;
         return stub->Reset(&c, r, &out);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "episodes"},
      {"an episode number that would overflow",
       [id](v1::WorldService::Stub* stub) {
         v1::ResetRequest r;
         r.set_world_id(id);
         r.add_envs(0);
         r.add_episodes(std::numeric_limits<int64_t>::max());
         v1::StepResponse out;
         grpc::ClientContext c;
         return stub->Reset(&c, r, &out);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "episodes[0]: must be in [0, 2^53]"},
      {"trajectory index too large",
       [id](v1::WorldService::Stub* stub) {
         v1::GetTrajectoryRequest r;
         r.set_world_id(id);
         r.set_index(5);
         v1::GetTrajectoryResponse out;
         grpc::ClientContext c;
         return stub->GetTrajectory(&c, r, &out);
       },
       grpc::StatusCode::NOT_FOUND, "index"},
      {"destroy unknown",
       [](v1::WorldService::Stub* stub) {
         v1::DestroyWorldRequest r;
         r.set_world_id("nope");
         v1::DestroyWorldResponse out;
         grpc::ClientContext c;
         return stub->DestroyWorld(&c, r, &out);
       },
       grpc::StatusCode::NOT_FOUND, "world_id"},
  };
  ExpectRefused(stub_.get(), cases);
  // The world is unchanged: a valid step now matches a fresh world's first step.
  const std::string twin = CreateTrainingWorld(2);
  v1::StepResponse twin_first;
  ASSERT_TRUE(Reset(twin, &twin_first).ok());
  v1::StepRequest step;
  for (int i = 0; i < per_world; ++i) step.add_actions(0.3f);
  v1::StepResponse a, b;
  step.set_world_id(id);
  grpc::ClientContext ca, cb;
  ASSERT_TRUE(stub_->Step(&ca, step, &a).ok());
  step.set_world_id(twin);
  ASSERT_TRUE(stub_->Step(&cb, step, &b).ok());
  ASSERT_EQ(a.observation_size(), b.observation_size());
  for (int i = 0; i < a.observation_size(); ++i) ASSERT_EQ(a.observation(i), b.observation(i));
}

// Bad worlds to create and bad geometry queries: each fails with a message
// naming the field.
// 243 bytes that asked for a > 3 GB octree before the cost was bounded: now
// built without an octree, and octree sonar in it refused.
constexpr char kSlabLayout[] =
    R"({"volume": {"min": [0, 0, 0], "max": [5000, 5000, 200]}, "hunters": [[10, 10, 50]],
        "evader": {"start": [20, 20, 50], "goal": [30, 30, 50]},
        "obstacles": [{"box": {"min": [100, 100, 0], "max": [4900, 4900, 200]}}]})";

TEST_F(WorldServiceTest, BadCreateAndGeometryRequestsGetClearErrors) {
  const std::vector<BadRequest> cases = {
      {"unknown scenario", CreateWith([](auto* r) { r->set_scenario("trainign"); }),
       grpc::StatusCode::NOT_FOUND, "scenario"},
      {"no source", CreateWith([](auto*) {}), grpc::StatusCode::INVALID_ARGUMENT,
       "scenario or layout_json"},
      {"bad layout", CreateWith([](auto* r) { r->set_layout_json("{\"hunters\": 3}"); }),
       grpc::StatusCode::INVALID_ARGUMENT, "layout_json: hunters"},
      {"truncated layout", CreateWith([](auto* r) { r->set_layout_json("{\"hunters\": [[1,"); }),
       grpc::StatusCode::INVALID_ARGUMENT, "invalid JSON"},
      {"too many envs", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_num_envs(65);
       }),
       grpc::StatusCode::RESOURCE_EXHAUSTED, "config.num_envs"},
      {"negative latency", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_latency(-1);
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "config.delay.latency"},
      {"certain loss", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_loss_probability(1.0);
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "config.delay.loss_probability"},
      {"negative extra latency", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_extra_latency_max(-2);
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "config.delay.extra_latency_max"},
      {"bad reward preset", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_reward("generous");
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "config.reward"},
      {"layout offset past 2^53", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_layout_offset(std::numeric_limits<int64_t>::max());
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "layout_offset"},
      {"bad warmup", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_warmup("maybe");
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "config.warmup"},
      {"unknown back-end", CreateWith([](auto* r) {
         r->set_scenario("training");
         r->mutable_config()->set_backend("raytracer");
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "config.backend: unknown \"raytracer\""},
      {"octree back-end in a box too large to mesh", CreateWith([](auto* r) {
         r->set_layout_json(kSlabLayout);
         r->mutable_config()->set_backend("octree");
       }),
       grpc::StatusCode::RESOURCE_EXHAUSTED, "obstacles"},
      {"path as scenario", CreateWith([](auto* r) { r->set_scenario("../../etc/passwd"); }),
       grpc::StatusCode::INVALID_ARGUMENT, "scenario"},
      {"file name as scenario", CreateWith([](auto* r) { r->set_scenario("training.json"); }),
       grpc::StatusCode::INVALID_ARGUMENT, "scenario: \"training.json\" is not a shipped"},
      {"a megabyte of scenario name",
       CreateWith([](auto* r) { r->set_scenario(std::string(1 << 20, 'x')); }),
       grpc::StatusCode::INVALID_ARGUMENT, "(1048576 bytes)"},
      {"octomap over the wire", CreateWith([](auto* r) {
         r->set_layout_json(
             R"({"hunters": [[1,1,1]], "evader": {"start": [5,5,5], "goal": [5,600,5]},
                                "octomap": {"file": "/etc/map.bt"}})");
       }),
       grpc::StatusCode::INVALID_ARGUMENT, "octomap"},
      {"octree sonar in a box too large to mesh",
       [](v1::WorldService::Stub* stub) {
         v1::CastSonarRequest r;
         r.mutable_geometry()->set_layout_json(kSlabLayout);
         r.set_backend("octree");
         r.mutable_pose()->set_x(10);
         r.mutable_pose()->set_y(10);
         r.mutable_pose()->set_z(50);
         v1::CastSonarResponse out;
         grpc::ClientContext c;
         return stub->CastSonar(&c, r, &out);
       },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "backend: octree"},
      {"sonar pose NaN",
       [](v1::WorldService::Stub* stub) {
         v1::CastSonarRequest r;
         r.mutable_geometry()->set_scenario("training");
         r.mutable_pose()->set_x(std::nan(""));
         v1::CastSonarResponse out;
         grpc::ClientContext c;
         return stub->CastSonar(&c, r, &out);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "pose"},
      {"sonar bad backend",
       [](v1::WorldService::Stub* stub) {
         v1::CastSonarRequest r;
         r.mutable_geometry()->set_scenario("training");
         r.set_backend("laser");
         v1::CastSonarResponse out;
         grpc::ClientContext c;
         return stub->CastSonar(&c, r, &out);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "backend"},
      {"motion without geometry",
       [](v1::WorldService::Stub* stub) {
         v1::CheckMotionRequest r;
         v1::CheckMotionResponse out;
         grpc::ClientContext c;
         return stub->CheckMotion(&c, r, &out);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "geometry"},
  };
  ExpectRefused(stub_.get(), cases);
}

TEST_F(WorldServiceTest, GeometryQueries) {
  v1::CastSonarRequest sonar;
  sonar.mutable_geometry()->set_scenario("training");
  auto* pose = sonar.mutable_pose();
  pose->set_x(100);
  pose->set_y(200);
  pose->set_z(50);
  pose->set_heading(0);  // facing W1's west face at x = 121.7
  v1::CastSonarResponse zones;
  grpc::ClientContext c1;
  ASSERT_TRUE(stub_->CastSonar(&c1, sonar, &zones).ok());
  ASSERT_EQ(zones.zones_size(), 6);
  EXPECT_NEAR(zones.nearest(), 21.7, 0.1);

  v1::CheckMotionRequest motion;
  motion.mutable_geometry()->set_scenario("training");
  motion.mutable_from()->set_x(100);
  motion.mutable_from()->set_y(200);
  motion.mutable_from()->set_z(50);
  motion.mutable_to()->set_x(130);
  motion.mutable_to()->set_y(200);
  motion.mutable_to()->set_z(50);
  v1::CheckMotionResponse result;
  grpc::ClientContext c2;
  ASSERT_TRUE(stub_->CheckMotion(&c2, motion, &result).ok());
  EXPECT_TRUE(result.collides());
  EXPECT_GT(result.first_contact(), 0.5);
  EXPECT_NEAR(result.clearance_from(), 21.7 - 2.0, 0.1);

  // On test-a-moving W1 patrols east from x = 200 at 1 m/s: a sonar facing
  // its west face from x = 140 (y = 200) sees it about 10 m farther 10 s
  // later (along its nearest ray, a little off the heading).
  v1::CastSonarRequest moving;
  moving.mutable_geometry()->set_scenario("test-a-moving");
  moving.mutable_pose()->set_x(140);
  moving.mutable_pose()->set_y(200);
  moving.mutable_pose()->set_z(50);
  double nearest[2];
  for (int k = 0; k < 2; ++k) {
    moving.set_time_s(10.0 * k);
    v1::CastSonarResponse out;
    grpc::ClientContext c;
    ASSERT_TRUE(stub_->CastSonar(&c, moving, &out).ok());
    nearest[k] = out.nearest();
  }
  EXPECT_NEAR(nearest[1] - nearest[0], 10.0, 0.05);
  moving.set_time_s(-1);
  v1::CastSonarResponse refused;
  grpc::ClientContext c3;
  const grpc::Status bad = stub_->CastSonar(&c3, moving, &refused);
  EXPECT_EQ(bad.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(bad.error_message().find("time_s"), std::string::npos) << bad.error_message();
}

// A PlanPath request on training from (x0, y0) to (x1, y1), both at 100 m.
v1::PlanPathRequest PlanRequestFor(double x0, double y0, double x1, double y1) {
  v1::PlanPathRequest r;
  r.mutable_geometry()->set_scenario("training");
  r.mutable_start()->set_x(x0);
  r.mutable_start()->set_y(y0);
  r.mutable_start()->set_z(100);
  r.mutable_goal()->set_x(x1);
  r.mutable_goal()->set_y(y1);
  r.mutable_goal()->set_z(100);
  r.set_time_budget_s(0.5);
  return r;
}

TEST_F(WorldServiceTest, PlanPath) {
  auto world = *geometry::World::Build(*geometry::LoadScenario("training"));
  // Round W1: every segment clear by the world's own capsule query.
  for (const char* planner : {"", "rrtconnect", "rrtstar"}) {
    v1::PlanPathRequest r = PlanRequestFor(160, 170, 160, 230);
    r.set_planner(planner);
    v1::PlanPathResponse out;
    grpc::ClientContext c;
    ASSERT_TRUE(stub_->PlanPath(&c, r, &out).ok()) << planner;
    EXPECT_EQ(out.outcome(), v1::PLAN_OUTCOME_EXACT) << planner;
    ASSERT_GE(out.path_size(), 3) << planner;
    EXPECT_GT(out.length(), 60.0);
    for (int i = 0; i + 1 < out.path_size(); ++i) {
      const auto& a = out.path(i);
      const auto& b = out.path(i + 1);
      const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
      EXPECT_FALSE(
          world->CheckMotion({{a.x(), a.y(), a.z()}, heading}, {{b.x(), b.y(), b.z()}, heading})
              .collides)
          << planner << " segment " << i;
    }
  }
  // Outcomes are values.
  struct Outcome {
    v1::PlanPathRequest request;
    v1::PlanOutcome outcome;
  } outcomes[] = {{PlanRequestFor(160, 200, 300, 450), v1::PLAN_OUTCOME_INVALID_START},
                  {PlanRequestFor(300, 450, 160, 200), v1::PLAN_OUTCOME_INVALID_GOAL}};
  for (const auto& o : outcomes) {
    v1::PlanPathResponse out;
    grpc::ClientContext c;
    ASSERT_TRUE(stub_->PlanPath(&c, o.request, &out).ok());
    EXPECT_EQ(out.outcome(), o.outcome);
    EXPECT_EQ(out.path_size(), 0);
  }
  // Bad requests name the field.
  struct Bad {
    std::function<void(v1::PlanPathRequest*)> edit;
    const char* field;
  } bad[] = {
      {[](v1::PlanPathRequest* r) {
         r->set_budget("wall");
         r->set_time_budget_s(0);
       },
       "time_budget_s"},
      {[](v1::PlanPathRequest* r) { r->set_time_budget_s(11); }, "time_budget_s"},
      {[](v1::PlanPathRequest* r) { r->set_time_budget_s(-1); }, "time_budget_s"},
      {[](v1::PlanPathRequest* r) { r->set_budget("fast"); }, "budget"},
      {[](v1::PlanPathRequest* r) { r->set_max_iterations(1000001); }, "max_iterations"},
      {[](v1::PlanPathRequest* r) { r->set_planner("prm"); }, "planner"},
      {[](v1::PlanPathRequest* r) { r->mutable_start()->set_x(NAN); }, "start"},
      {[](v1::PlanPathRequest* r) { r->mutable_goal()->set_z(INFINITY); }, "goal"},
      {[](v1::PlanPathRequest* r) { r->clear_geometry(); }, "geometry"},
  };
  for (const auto& b : bad) {
    v1::PlanPathRequest r = PlanRequestFor(160, 170, 160, 230);
    b.edit(&r);
    v1::PlanPathResponse out;
    grpc::ClientContext c;
    const grpc::Status s = stub_->PlanPath(&c, r, &out);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << b.field;
    EXPECT_NE(s.error_message().find(b.field), std::string::npos) << s.error_message();
  }
}

TEST_F(WorldServiceTest, PlanPathBudgets) {
  // Under the iteration budget (the default) a seeded request repeats; with
  // the wall-clock budget it is answered too.
  {
    v1::PlanPathRequest r = PlanRequestFor(160, 170, 160, 230);
    r.set_time_budget_s(0);  // no cap but the service's own
    r.set_max_iterations(800);
    r.set_seed(5);
    v1::PlanPathResponse first, second;
    grpc::ClientContext c1, c2;
    ASSERT_TRUE(stub_->PlanPath(&c1, r, &first).ok());
    ASSERT_TRUE(stub_->PlanPath(&c2, r, &second).ok());
    EXPECT_FALSE(first.direct());
    EXPECT_GT(first.iterations(), 0u);
    EXPECT_LE(first.iterations(), 801u);
    first.clear_plan_time_s();
    second.clear_plan_time_s();
    EXPECT_EQ(first.SerializeAsString(), second.SerializeAsString());
    r.set_budget("wall");
    r.set_time_budget_s(0.5);
    v1::PlanPathResponse wall;
    grpc::ClientContext c3;
    ASSERT_TRUE(stub_->PlanPath(&c3, r, &wall).ok());
    EXPECT_EQ(wall.outcome(), v1::PLAN_OUTCOME_EXACT);
  }
  // The RPC deadline caps an iteration budget that would take minutes (RRT*
  // with no cost threshold spends all of it).
  {
    v1::PlanPathRequest r = PlanRequestFor(160, 170, 160, 230);
    r.set_time_budget_s(0);
    r.set_planner("rrtstar");
    r.set_rrtstar_cost_factor(0.0);
    r.set_max_iterations(1000000);
    v1::PlanPathResponse out;
    grpc::ClientContext c;
    c.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(1));
    ASSERT_TRUE(stub_->PlanPath(&c, r, &out).ok());
    EXPECT_EQ(out.outcome(), v1::PLAN_OUTCOME_EXACT);
    EXPECT_LT(out.iterations(), 1000000u);
  }
}

// An expert served with the world acts as the scripted hunters would on the
// same observations, step by step through auto-resets, and driving the world
// with its actions is running those hunters.
TEST_F(WorldServiceTest, AServedExpertsActionsAreTheScriptedHuntersOwn) {
  v1::CreateWorldRequest create;
  create.set_scenario("training");
  v1::WorldConfig& wc = *create.mutable_config();
  wc.set_num_envs(2);
  wc.set_seed(77);
  wc.set_jitter(true);
  wc.set_max_steps(60);
  wc.set_expert("scripted-v2");
  ServedExpertRun run;
  const auto scripted = [](const sim::EnvSpec& spec, const geometry::World&,
                           const geometry::Layout& layout) -> std::unique_ptr<sim::Policy> {
    return std::make_unique<sim::ScriptedPolicy>(
        spec, *sim::ScriptedVariant("scripted-v2", layout.capture));
  };
  // two episodes per env, through auto-resets
  ASSERT_NO_FATAL_FAILURE(ExpectServedExpertActsAs(create, scripted, 130, &run));
  v1::StepResponse reply;
  ASSERT_TRUE(Reset(run.world_id, &reply).ok());
  EXPECT_EQ(reply.expert_action_size(), 2 * 6 * 3);
  EXPECT_GE(run.ended, 4) << "the comparison went through episode ends";
  // Without an expert a reply holds none; planners and unknown names are refused.
  const std::string plain = CreateTrainingWorld(1);
  {
    grpc::ClientContext c;
    v1::ResetRequest r;
    r.set_world_id(plain);
    ASSERT_TRUE(stub_->Reset(&c, r, &reply).ok());
    EXPECT_EQ(reply.expert_action_size(), 0);
  }
  // Unknown names, a planner over a set of layouts or over too many envs
  // are refused, naming config.expert.
  struct Bad {
    std::string expert, scenario;
    int envs;
    grpc::StatusCode code;
  } bad_experts[] = {
      {"scripted-v9", "training", 2, grpc::StatusCode::INVALID_ARGUMENT},
      {"ompl", "gen:5000000:3", 2, grpc::StatusCode::INVALID_ARGUMENT},
      {"ompl-v2", "training", 17, grpc::StatusCode::RESOURCE_EXHAUSTED},
  };
  for (const Bad& b : bad_experts) {
    v1::CreateWorldRequest bad = create;
    bad.set_scenario(b.scenario);
    bad.mutable_config()->set_expert(b.expert);
    bad.mutable_config()->set_num_envs(b.envs);
    grpc::ClientContext c;
    v1::CreateWorldResponse out;
    const grpc::Status s = stub_->CreateWorld(&c, bad, &out);
    EXPECT_EQ(s.error_code(), b.code) << b.expert << ": " << s.error_message();
    EXPECT_EQ(s.error_message().rfind("config.expert: ", 0), 0u) << s.error_message();
  }
  EXPECT_TRUE(DestroyWorld(run.world_id).ok());
  EXPECT_TRUE(DestroyWorld(plain).ok());
}

// A planner expert served with the world plans as the OMPL planner hunters
// would on the same observations (iteration-bounded plans repeat exactly).
TEST_F(WorldServiceTest, AServedPlannerExpertActsAsThePlannerHunters) {
  v1::CreateWorldRequest create;
  create.set_scenario("training");
  v1::WorldConfig& wc = *create.mutable_config();
  wc.set_num_envs(2);
  wc.set_seed(78);
  wc.set_jitter(true);
  wc.set_max_steps(40);
  wc.set_expert("ompl-v2");
  ServedExpertRun run;
  const auto planner = [](const sim::EnvSpec& spec, const geometry::World& world,
                          const geometry::Layout&) -> std::unique_ptr<sim::Policy> {
    return std::make_unique<planning::PlannerPolicy>(spec, world,
                                                     *planning::PlannerVariant("ompl-v2"));
  };
  // through the auto-resets at step 40
  ASSERT_NO_FATAL_FAILURE(ExpectServedExpertActsAs(create, planner, 50, &run));
  EXPECT_GE(run.ended, 2) << "the comparison went through episode ends";
  EXPECT_GT(static_cast<const planning::PlannerPolicy&>(*run.expert).stats().plans, 0)
      << "the planner hunters planned";
  EXPECT_TRUE(DestroyWorld(run.world_id).ok());
}

// A world serving a predictor slot returns the observations the slot makes
// of its own (through the auto-resets' final observations), and its expert
// labels those observations, as DAgger labels a run's behind its slot.
TEST_F(WorldServiceTest, AServedPredictorSlotRewritesTheCollaboratorsBeforeTheExpertActs) {
  v1::CreateWorldRequest create;
  create.set_scenario("training");
  v1::WorldConfig& wc = *create.mutable_config();
  wc.set_num_envs(3);
  wc.set_seed(91);
  wc.set_jitter(true);
  wc.set_max_steps(30);
  wc.set_latency(3);
  wc.set_expert("scripted-v2");
  const auto create_world = [&](const std::string& predictor) {
    wc.set_predictor(predictor);
    v1::CreateWorldResponse created;
    grpc::ClientContext c;
    const grpc::Status s = stub_->CreateWorld(&c, create, &created);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return created.world_id();
  };
  const std::string served = create_world("dead_reckoning"), plain = create_world("");
  auto layout = *geometry::LoadScenario("training");
  auto config = wire::ConfigFromProto(wc, &layout);
  ASSERT_TRUE(config.ok()) << config.status();
  auto local = *sim::LocalBatchedEnv::Create(*geometry::World::Build(layout), *config);
  auto slot = *learner::PredictorSlot::Create(local->spec(), 3, "dead_reckoning");
  sim::ScriptedPolicy expert(local->spec(), *sim::ScriptedVariant("scripted-v2", layout.capture));
  sim::BatchStep step;
  std::vector<float> want;
  ASSERT_TRUE(local->Reset(&step).ok());
  ASSERT_TRUE(slot->Started({0, 1, 2}, &step).ok());
  expert.Act(step, &want);
  v1::StepResponse got, plain_got;
  for (const auto& [id, reply] : {std::pair{served, &got}, std::pair{plain, &plain_got}}) {
    grpc::ClientContext c;
    v1::ResetRequest r;
    r.set_world_id(id);
    ASSERT_TRUE(stub_->Reset(&c, r, reply).ok());
  }
  const auto floats = [](const auto& field) {
    return std::vector<float>(field.begin(), field.end());
  };
  int ended = 0, rewritten = 0, labelled_otherwise = 0;
  for (int t = 0; t < 40; ++t) {  // through the auto-resets at step 30
    ASSERT_EQ(floats(got.observation()), step.observation) << "step " << t;
    ASSERT_EQ(floats(got.expert_action()), want) << "step " << t;
    rewritten += floats(got.observation()) != floats(plain_got.observation());
    labelled_otherwise += floats(got.expert_action()) != floats(plain_got.expert_action());
    for (int i = 0; i < got.ended_size(); ++i) {
      const int env = got.ended(i).env(), n = static_cast<int>(step.observation.size()) / 3;
      const std::vector<float> final(step.final_observation.begin() + env * n,
                                     step.final_observation.begin() + (env + 1) * n);
      ASSERT_EQ(std::vector<float>(got.final_observation().begin() + i * n,
                                   got.final_observation().begin() + (i + 1) * n),
                final)
          << "step " << t << ", env " << env;
    }
    const std::vector<float> actions = want;
    for (const auto& [id, reply] : {std::pair{served, &got}, std::pair{plain, &plain_got}}) {
      grpc::ClientContext c;
      v1::StepRequest r;
      r.set_world_id(id);
      r.mutable_actions()->Add(actions.begin(), actions.end());
      ASSERT_TRUE(stub_->Step(&c, r, reply).ok());
    }
    ASSERT_TRUE(local->Step(actions, &step).ok());
    ASSERT_TRUE(slot->Stepped(&step).ok());
    expert.Act(step, &want);
    ended += got.ended_size();
  }
  EXPECT_GE(ended, 3) << "the comparison went through episode ends";
  EXPECT_GT(rewritten, 30) << "the slot changed what the world returns";
  EXPECT_GT(labelled_otherwise, 0) << "the expert labels the slot's observations";
  EXPECT_TRUE(DestroyWorld(served).ok());
  EXPECT_TRUE(DestroyWorld(plain).ok());
}

// Without auto-reset, an ended env stays ended behind the slot too: its
// observation is its final one, rewritten alike, until it is reset.
TEST_F(WorldServiceTest, AServedPredictorSlotKeepsAnEndedEpisodeEndedWithoutAutoReset) {
  v1::CreateWorldRequest create;
  create.set_scenario("training");
  create.mutable_config()->set_num_envs(2);
  create.mutable_config()->set_max_steps(12);
  create.mutable_config()->set_latency(3);
  create.mutable_config()->set_predictor("kalman");
  v1::CreateWorldResponse created;
  {
    grpc::ClientContext c;
    ASSERT_TRUE(stub_->CreateWorld(&c, create, &created).ok());
  }
  v1::StepResponse reply;
  {
    grpc::ClientContext c;
    v1::ResetRequest r;
    r.set_world_id(created.world_id());
    ASSERT_TRUE(stub_->Reset(&c, r, &reply).ok());
  }
  const int h = created.spec().num_hunters();
  for (int t = 0; t < 12 && reply.ended_size() == 0; ++t) {
    grpc::ClientContext c;
    v1::StepRequest r;
    r.set_world_id(created.world_id());
    r.set_no_auto_reset(true);
    for (int k = 0; k < 2 * h * 3; ++k) r.add_actions(0.0f);
    ASSERT_TRUE(stub_->Step(&c, r, &reply).ok());
  }
  ASSERT_GT(reply.ended_size(), 0) << "the episodes time out at step 12";
  const int n = reply.observation_size() / 2;
  for (int i = 0; i < reply.ended_size(); ++i) {
    const int env = reply.ended(i).env();
    EXPECT_EQ(std::vector<float>(reply.observation().begin() + env * n,
                                 reply.observation().begin() + (env + 1) * n),
              std::vector<float>(reply.final_observation().begin() + i * n,
                                 reply.final_observation().begin() + (i + 1) * n))
        << "env " << env;
  }
  EXPECT_TRUE(DestroyWorld(created.world_id()).ok());
}

// The experts' earlier names (scripted, ompl) serve the hunters they named,
// scripted-v1 and ompl-v1: the same actions, step by step.
TEST_F(WorldServiceTest, AnExpertsEarlierNameServesTheSameHunters) {
  for (const auto& [earlier, today] :
       {std::pair{"scripted", "scripted-v1"}, std::pair{"ompl", "ompl-v1"}}) {
    std::vector<std::string> ids;
    std::vector<v1::StepResponse> replies(2);
    for (const std::string expert : {earlier, today}) {
      v1::CreateWorldRequest create;
      create.set_scenario("training");
      create.mutable_config()->set_num_envs(2);
      create.mutable_config()->set_seed(5);
      create.mutable_config()->set_expert(expert);
      v1::CreateWorldResponse created;
      grpc::ClientContext c;
      const grpc::Status s = stub_->CreateWorld(&c, create, &created);
      ASSERT_TRUE(s.ok()) << expert << ": " << s.error_message();
      ids.push_back(created.world_id());
    }
    for (int w = 0; w < 2; ++w) {
      grpc::ClientContext c;
      v1::ResetRequest r;
      r.set_world_id(ids[w]);
      ASSERT_TRUE(stub_->Reset(&c, r, &replies[w]).ok());
    }
    for (int t = 0; t < 12; ++t) {
      ASSERT_FALSE(replies[0].expert_action().empty());
      ASSERT_EQ(
          std::vector<float>(replies[0].expert_action().begin(), replies[0].expert_action().end()),
          std::vector<float>(replies[1].expert_action().begin(), replies[1].expert_action().end()))
          << earlier << ", step " << t;
      const std::vector<float> actions(replies[0].expert_action().begin(),
                                       replies[0].expert_action().end());
      for (int w = 0; w < 2; ++w) {
        grpc::ClientContext c;
        v1::StepRequest r;
        r.set_world_id(ids[w]);
        r.mutable_actions()->Add(actions.begin(), actions.end());
        ASSERT_TRUE(stub_->Step(&c, r, &replies[w]).ok());
      }
    }
    for (const std::string& id : ids) EXPECT_TRUE(DestroyWorld(id).ok());
  }
}

// The learned predictors are not served, nor are unknown names; each is
// refused naming config.predictor, and no world is kept.
TEST_F(WorldServiceTest, AWorldRefusesAPredictorItCannotServe) {
  for (const std::string name : {"ssig", "mlp", "tarot"}) {
    v1::CreateWorldRequest create;
    create.set_scenario("training");
    create.mutable_config()->set_num_envs(1);
    create.mutable_config()->set_predictor(name);
    v1::CreateWorldResponse created;
    grpc::ClientContext c;
    const grpc::Status s = stub_->CreateWorld(&c, create, &created);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << name;
    EXPECT_NE(s.error_message().find("config.predictor: "), std::string::npos) << s.error_message();
    EXPECT_NE(s.error_message().find("dead_reckoning"), std::string::npos) << s.error_message();
    EXPECT_TRUE(created.world_id().empty());
  }
}

TEST_F(WorldServiceTest, EightClientsStepConcurrently) {
  std::vector<std::thread> clients;
  std::atomic<int> failures{0};
  for (int c = 0; c < 8; ++c) {
    clients.emplace_back([&, c] {
      auto stub = v1::WorldService::NewStub(
          grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()));
      v1::CreateWorldRequest create;
      create.set_scenario(c % 2 ? "test-a" : "training");
      create.mutable_config()->set_num_envs(4);
      create.mutable_config()->set_seed(c);
      v1::CreateWorldResponse world;
      grpc::ClientContext cc;
      if (!stub->CreateWorld(&cc, create, &world).ok()) {
        ++failures;
        return;
      }
      v1::ResetRequest reset;
      reset.set_world_id(world.world_id());
      v1::StepResponse out;
      grpc::ClientContext rc;
      if (!stub->Reset(&rc, reset, &out).ok()) ++failures;
      for (int t = 0; t < 100; ++t) {
        v1::StepRequest step;
        step.set_world_id(world.world_id());
        for (int k = 0; k < 4 * 6 * 3; ++k) step.add_actions(std::sin(t + k + c));
        grpc::ClientContext sc;
        if (!stub->Step(&sc, step, &out).ok() || out.observation_size() != 4 * 6 * 40) ++failures;
      }
      v1::DestroyWorldRequest destroy;
      destroy.set_world_id(world.world_id());
      v1::DestroyWorldResponse done;
      grpc::ClientContext dc;
      if (!stub->DestroyWorld(&dc, destroy, &done).ok()) ++failures;
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(failures.load(), 0);
}

// A CreateWorld whose deadline passes while its world is built keeps no
// world: after 20 such calls the server has as many free slots as before.
// Each asks for 16 layouts no call has built (generated ones, 10-60 ms), so
// its world is ready well after its 0.5 ms. The server's view of a deadline
// is up to a few ms later than the client's (it counts from when the call
// arrived); a world built inside that gap is answered, lost by the client,
// and destroyed after --unclaimed-ttl (2 s here; the reaper looks every 5 s).
TEST(WorldServiceDeadlineTest, AWorldBuiltAfterItsDeadlineIsNotKept) {
  ServerProcess server(0, {"--max-worlds", "20", "--max-envs", "64", "--unclaimed-ttl", "2"});
  ASSERT_GT(server.port(), 0);
  auto stub = v1::WorldService::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  auto destroy = [&](const std::string& id) {
    v1::DestroyWorldRequest request;
    request.set_world_id(id);
    v1::DestroyWorldResponse response;
    grpc::ClientContext context;
    return stub->DestroyWorld(&context, request, &response);
  };
  auto free_slots = [&] {
    std::vector<std::string> ids;
    for (int i = 0; i < 30; ++i) {
      v1::CreateWorldRequest r;
      r.set_scenario("training");
      v1::CreateWorldResponse out;
      grpc::ClientContext c;
      if (!stub->CreateWorld(&c, r, &out).ok()) break;
      ids.push_back(out.world_id());
    }
    for (const auto& id : ids) EXPECT_TRUE(destroy(id).ok());
    return ids.size();
  };
  const size_t before = free_slots();
  ASSERT_GT(before, 0u);
  int timed_out = 0;
  for (int i = 0; i < 20; ++i) {
    v1::CreateWorldRequest r;
    r.set_scenario("gen:" + std::to_string(8100000 + 16 * i) + ":16");
    r.mutable_config()->set_num_envs(32);
    v1::CreateWorldResponse out;
    grpc::ClientContext c;
    c.set_deadline(std::chrono::system_clock::now() + std::chrono::microseconds(500));
    const grpc::Status s = stub->CreateWorld(&c, r, &out);
    if (s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) ++timed_out;
    if (s.ok()) {
      EXPECT_TRUE(destroy(out.world_id()).ok());
    }
  }
  EXPECT_GT(timed_out, 0);
  // The server finishes the calls the client gave up on in its own time (a
  // loaded machine takes seconds); a world left unclaimed is reaped within
  // the TTL plus one reaper period.
  size_t after = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while ((after = free_slots()) != before && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_EQ(after, before);
  EXPECT_EQ(server.Stop(), 0);
}

TEST_F(WorldServiceTest, AFullVolumeLayoutOfFourThousandBoxesIsBuiltWithinItsCountedBudget) {
  const std::string layout = testing::FullFootprintSlabsJson();
  v1::CreateWorldRequest request;
  request.set_layout_json(layout);
  v1::CreateWorldResponse created;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  const grpc::Status s = stub_->CreateWorld(&context, request, &created);
  ASSERT_TRUE(s.ok()) << s.error_message();
  // The grid's 64 MiB budget, and a few hundred bytes for each box's
  // collision object, tree node and copies.
  EXPECT_GT(created.geometry_bytes(), uint64_t{4096} * 200);
  EXPECT_LE(created.geometry_bytes(),
            geometry::WorldOptions{}.max_grid_bytes + (uint64_t{16} << 20));
  // Its sonar (no world needed) and its episodes answer.
  v1::CastSonarRequest cast;
  cast.mutable_geometry()->set_layout_json(layout);
  cast.mutable_pose()->set_x(300);
  cast.mutable_pose()->set_y(300);
  cast.mutable_pose()->set_z(100.005);  // inside slab 2000
  v1::CastSonarResponse reading;
  grpc::ClientContext cast_context;
  const grpc::Status cs = stub_->CastSonar(&cast_context, cast, &reading);
  ASSERT_TRUE(cs.ok()) << cs.error_message();
  ASSERT_GT(reading.zones_size(), 0);
  for (const auto& zone : reading.zones()) EXPECT_EQ(zone.distance(), 0.0);
  v1::StepResponse reset;
  ASSERT_TRUE(Reset(created.world_id(), &reset).ok());
  EXPECT_TRUE(DestroyWorld(created.world_id()).ok());
}

// The race the deadline check cannot close: the deadline passes after the
// server's last check, so the reply never reaches the creator. A fault point
// holds every reply past its deadline; the world nobody can name is
// destroyed after --unclaimed-ttl, while a world its creator used stays.
TEST(WorldServiceFaultTest, AWorldWhoseReplyCameTooLateIsDestroyedAfterTheUnclaimedTtl) {
  setenv("AUVHUNT_FAULT", "create-reply-late", 1);
  ServerProcess server(0, {"--max-worlds", "2", "--unclaimed-ttl", "5", "--ttl", "900"});
  unsetenv("AUVHUNT_FAULT");
  ASSERT_GT(server.port(), 0);
  auto stub = v1::WorldService::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  auto create = [&](v1::CreateWorldResponse* out) {
    v1::CreateWorldRequest r;
    r.set_scenario("training");
    grpc::ClientContext c;
    c.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(1));
    return stub->CreateWorld(&c, r, out);
  };
  v1::CreateWorldResponse lost;
  EXPECT_EQ(create(&lost).error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_TRUE(lost.world_id().empty());
  // The lost world holds one of the two slots until it expires; the second
  // slot's world is created by a call without a deadline, and named.
  v1::CreateWorldRequest kept_request;
  kept_request.set_scenario("training");
  v1::CreateWorldResponse kept;
  {
    grpc::ClientContext c;
    ASSERT_TRUE(stub->CreateWorld(&c, kept_request, &kept).ok());
  }
  auto get_spec = [&](const std::string& id) {
    v1::GetSpecRequest r;
    r.set_world_id(id);
    v1::GetSpecResponse out;
    grpc::ClientContext c;
    return stub->GetSpec(&c, r, &out);
  };
  ASSERT_TRUE(get_spec(kept.world_id()).ok());
  {
    v1::CreateWorldResponse third;
    grpc::ClientContext c;
    EXPECT_EQ(stub->CreateWorld(&c, kept_request, &third).error_code(),
              grpc::StatusCode::RESOURCE_EXHAUSTED);
  }
  // The server's reaper looks every 5 s.
  bool freed = false;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (!freed && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    v1::CreateWorldResponse again;
    grpc::ClientContext c;
    freed = stub->CreateWorld(&c, kept_request, &again).ok();
  }
  EXPECT_TRUE(freed) << "the unclaimed world still holds its slot";
  EXPECT_TRUE(get_spec(kept.world_id()).ok()) << "a world its creator used is kept";
  EXPECT_EQ(server.Stop(), 0);
}

// A StepStream call that sends `messages` as raw bytes, then reads every
// reply; returns its final status and counts the replies.
grpc::Status RawStepStream(const std::shared_ptr<grpc::Channel>& channel,
                           const std::vector<std::string>& messages, int* replies) {
  grpc::GenericStub generic(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::CompletionQueue cq;
  auto call = generic.PrepareCall(&context, "/auvhunt.v1.WorldService/StepStream", &cq);
  void* tag = nullptr;
  bool ok = false;
  auto wait = [&] { return cq.Next(&tag, &ok) && ok; };
  call->StartCall(reinterpret_cast<void*>(1));
  wait();
  for (const std::string& bytes : messages) {
    grpc::Slice slice(bytes);
    grpc::ByteBuffer buffer(&slice, 1);
    call->Write(buffer, reinterpret_cast<void*>(2));
    if (!wait()) break;
  }
  call->WritesDone(reinterpret_cast<void*>(3));
  wait();
  *replies = 0;
  for (;;) {
    grpc::ByteBuffer reply;
    call->Read(&reply, reinterpret_cast<void*>(4));
    if (!wait()) break;
    ++*replies;
  }
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  wait();
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  return status;
}

// StepStream steps each request in order; a message that is not a
// StepRequest ends it with INVALID_ARGUMENT, as does a bad request.
TEST_F(WorldServiceTest, StepStreamRefusesWhatIsNotAStepRequest) {
  const std::string id = CreateTrainingWorld(1);
  v1::StepResponse first;
  ASSERT_TRUE(Reset(id, &first).ok());
  v1::StepRequest step;
  step.set_world_id(id);
  for (int i = 0; i < 6 * 3; ++i) step.add_actions(0.1f);
  const std::string good = step.SerializeAsString();
  int replies = 0;
  grpc::Status s = RawStepStream(channel_, {good, good, good}, &replies);
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(replies, 3);
  // Field 2 (the packed actions) 3 bytes long: no float32 array.
  const std::string garbage(
      "\x12\x03"
      "abc",
      5);
  s = RawStepStream(channel_, {good, garbage, good}, &replies);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_NE(s.error_message().find("request #1"), std::string::npos) << s.error_message();
  EXPECT_EQ(replies, 1);
  s = RawStepStream(channel_, {std::string("\xff\xff\xff\xff", 4)}, &replies);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  v1::StepRequest few = step;
  few.mutable_actions()->Truncate(5);
  s = RawStepStream(channel_, {good, few.SerializeAsString()}, &replies);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("actions"), std::string::npos) << s.error_message();
  EXPECT_EQ(replies, 1);
  EXPECT_TRUE(DestroyWorld(id).ok());
}

// Recording is off unless asked for: an ended episode leaves no trajectory.
TEST_F(WorldServiceTest, WorldsRecordNothingUnlessAsked) {
  for (bool keep : {false, true}) {
    v1::CreateWorldRequest r;
    r.set_scenario("training");
    r.mutable_config()->set_max_steps(2);
    if (keep) r.mutable_config()->set_keep_trajectories(1);
    v1::CreateWorldResponse created;
    grpc::ClientContext c;
    ASSERT_TRUE(stub_->CreateWorld(&c, r, &created).ok());
    v1::StepResponse out;
    ASSERT_TRUE(Reset(created.world_id(), &out).ok());
    for (int t = 0; t < 2; ++t) {
      v1::StepRequest step;
      step.set_world_id(created.world_id());
      for (int i = 0; i < 6 * 3; ++i) step.add_actions(0.0f);
      grpc::ClientContext cs;
      ASSERT_TRUE(stub_->Step(&cs, step, &out).ok());
    }
    ASSERT_EQ(out.ended_size(), 1);
    v1::GetTrajectoryRequest get;
    get.set_world_id(created.world_id());
    v1::GetTrajectoryResponse trajectory;
    grpc::ClientContext cg;
    const grpc::Status s = stub_->GetTrajectory(&cg, get, &trajectory);
    EXPECT_EQ(s.ok(), keep) << s.error_message();
    if (!keep) {
      EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    }
    EXPECT_TRUE(DestroyWorld(created.world_id()).ok());
  }
}

TEST_F(WorldServiceTest, WorldLimitIsResourceExhausted) {
  std::vector<std::string> ids;
  grpc::Status last;
  for (int i = 0; i < 30 && last.ok(); ++i) {
    v1::CreateWorldRequest r;
    r.set_scenario("test-b");
    v1::CreateWorldResponse out;
    grpc::ClientContext c;
    last = stub_->CreateWorld(&c, r, &out);
    if (last.ok()) ids.push_back(out.world_id());
  }
  EXPECT_EQ(last.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(last.error_message().find("worlds"), std::string::npos);
  for (const auto& id : ids) EXPECT_TRUE(DestroyWorld(id).ok());
}

// The threads of a process, from /proc.
int ThreadsOf(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("Threads:", 0) == 0) return std::atoi(line.c_str() + 8);
  }
  return -1;
}

// 50 concurrent PlanPath calls on a server capped at 6 handler threads: its
// threads stay within the cap over its idle count (uncapped, they grow by
// one per call), and every call is answered, refused as RESOURCE_EXHAUSTED or
// ends at its deadline, nothing else.
// Replies that could exceed the server's send limit are refused before any
// state changes: a world too large to reply at all is not created, and a
// Reset asking for global state the limit cannot hold resets nothing.
TEST(WorldServiceReplyLimitTest, RepliesOverTheSendLimitAreRefusedFirst) {
  ServerProcess server(0,
                       {"--max-message-mb", "1", "--max-envs", "4096", "--max-total-envs", "8192"});
  ASSERT_GT(server.port(), 0);
  auto stub = v1::WorldService::NewStub(
      grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  auto create = [&](int envs, v1::CreateWorldResponse* out) {
    v1::CreateWorldRequest r;
    r.set_scenario("training");
    r.mutable_config()->set_num_envs(envs);
    grpc::ClientContext c;
    return stub->CreateWorld(&c, r, out);
  };
  v1::CreateWorldResponse small;
  ASSERT_TRUE(create(1, &small).ok());
  const sim::EnvSpec spec = wire::FromProto(small.spec());
  constexpr size_t kLimit = 1 << 20;
  int envs = 1;
  while (wire::StepReplyBytesBound(spec, envs, true) <= kLimit) ++envs;
  ASSERT_LE(wire::StepReplyBytesBound(spec, envs, false), kLimit) << envs;

  v1::CreateWorldResponse huge;
  const grpc::Status refused = create(4096, &huge);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.error_message().find("config.num_envs"), std::string::npos)
      << refused.error_message();

  v1::CreateWorldResponse world;
  ASSERT_TRUE(create(envs, &world).ok());
  v1::ResetRequest reset;
  reset.set_world_id(world.world_id());
  v1::StepResponse out;
  {
    grpc::ClientContext c;
    ASSERT_TRUE(stub->Reset(&c, reset, &out).ok());
  }
  reset.add_envs(0);
  reset.set_want_global_state(true);
  {
    grpc::ClientContext c;
    const grpc::Status s = stub->Reset(&c, reset, &out);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_NE(s.error_message().find("want_global_state"), std::string::npos) << s.error_message();
  }
  // Env 0 still runs episode 0: the refused Reset did not restart it.
  v1::StepRequest step;
  step.set_world_id(world.world_id());
  for (int i = 0; i < envs * 6 * 3; ++i) step.add_actions(0.0f);
  grpc::ClientContext c;
  ASSERT_TRUE(stub->Step(&c, step, &out).ok());
  ASSERT_EQ(out.episode_size(), envs);
  EXPECT_EQ(out.episode(0), 0);
  EXPECT_LE(out.ByteSizeLong(), kLimit);
}

TEST(WorldServiceThreadsTest, ConcurrentCallsStayWithinTheHandlerThreadCap) {
  ServerProcess server(0, {"--threads", "1", "--max-handler-threads", "6"});
  ASSERT_GT(server.port(), 0);
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::WorldService::NewStub(channel);
  {
    v1::PlanPathRequest warm = PlanRequestFor(160, 170, 160, 230);
    v1::PlanPathResponse out;
    grpc::ClientContext c;
    ASSERT_TRUE(stub->PlanPath(&c, warm, &out).ok());
  }
  const int idle = ThreadsOf(server.pid());
  ASSERT_GT(idle, 0);
  std::atomic<int> answered{0}, exhausted{0}, other{0};
  std::atomic<bool> done{false};
  int peak = idle;
  std::thread sampler([&] {
    while (!done) {
      peak = std::max(peak, ThreadsOf(server.pid()));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::vector<std::thread> clients;
  for (int i = 0; i < 50; ++i) {
    clients.emplace_back([&, i] {
      // RRT* without a cost threshold plans until the call's deadline.
      v1::PlanPathRequest r = PlanRequestFor(160, 170, 160, 230);
      r.set_time_budget_s(0);
      r.set_planner("rrtstar");
      r.set_rrtstar_cost_factor(0.0);
      r.set_max_iterations(1000000);
      r.set_seed(i);
      v1::PlanPathResponse out;
      grpc::ClientContext c;
      c.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(400));
      const grpc::Status s = stub->PlanPath(&c, r, &out);
      if (s.ok()) {
        ++answered;
      } else if (s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
        ++exhausted;
      } else if (s.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED) {
        ++other;
      }
    });
  }
  for (auto& t : clients) t.join();
  done = true;
  sampler.join();
  EXPECT_EQ(other.load(), 0);
  EXPECT_GT(answered.load(), 0);
  EXPECT_LE(peak, idle + 6) << "idle " << idle << ", peak " << peak;
}

}  // namespace
}  // namespace auvhunt
