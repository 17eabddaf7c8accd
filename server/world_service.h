// The gRPC WorldService: converts messages to core structs, delegates to the
// WorldRegistry and the hosted batches, converts back. Every request is
// validated (its bearer token first, when the server takes tokens); no
// exception leaves a handler.
#ifndef AUVHUNT_SERVER_WORLD_SERVICE_H_
#define AUVHUNT_SERVER_WORLD_SERVICE_H_

#include "auvhunt/v1/world.grpc.pb.h"
#include "proto/credentials.h"
#include "server/world_registry.h"

namespace auvhunt::server {

// The most envs a world with a planner expert ("ompl-v1", "ompl-v2") may have:
// the planner hunters plan for every env on every Step that needs a plan.
inline constexpr int kMaxPlannerExpertEnvs = 16;

// What the service is allowed to send.
struct WorldServiceOptions {
  // The server's send limit: a world whose Reset or Step reply could be
  // larger is refused (RESOURCE_EXHAUSTED) before any state changes.
  size_t max_reply_bytes = size_t{64} << 20;
  // The bearer tokens every call but health must carry (none = no check). A
  // world belongs to the token that created it: other tokens cannot see it.
  wire::TokenCheck tokens;
  // A fault point for tests (AUVHUNT_FAULT=create-reply-late in
  // auvhunt-world): CreateWorld waits past the call's deadline after its
  // last check, so its creator never gets the new world's id.
  bool reply_after_deadline = false;
};

// StepStream is served through the callback API on raw messages (a
// malformed message must end the stream with INVALID_ARGUMENT); every other
// method is synchronous.
class WorldServiceImpl final
    : public v1::WorldService::WithRawCallbackMethod_StepStream<v1::WorldService::Service> {
 public:
  // `registry` must outlive the service.
  explicit WorldServiceImpl(WorldRegistry* registry, const WorldServiceOptions& options = {})
      : registry_(registry), options_(options) {}

  grpc::Status ListScenarios(grpc::ServerContext*, const v1::ListScenariosRequest*,
                             v1::ListScenariosResponse*) override;
  grpc::Status ValidateLayout(grpc::ServerContext*, const v1::ValidateLayoutRequest*,
                              v1::ValidateLayoutResponse*) override;
  grpc::Status CreateWorld(grpc::ServerContext*, const v1::CreateWorldRequest*,
                           v1::CreateWorldResponse*) override;
  grpc::Status GetSpec(grpc::ServerContext*, const v1::GetSpecRequest*,
                       v1::GetSpecResponse*) override;
  grpc::Status Reset(grpc::ServerContext*, const v1::ResetRequest*, v1::StepResponse*) override;
  grpc::Status Step(grpc::ServerContext*, const v1::StepRequest*, v1::StepResponse*) override;
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* StepStream(
      grpc::CallbackServerContext* context) override;
  grpc::Status GetTrajectory(grpc::ServerContext*, const v1::GetTrajectoryRequest*,
                             v1::GetTrajectoryResponse*) override;
  grpc::Status DestroyWorld(grpc::ServerContext*, const v1::DestroyWorldRequest*,
                            v1::DestroyWorldResponse*) override;
  grpc::Status CastSonar(grpc::ServerContext*, const v1::CastSonarRequest*,
                         v1::CastSonarResponse*) override;
  grpc::Status CheckMotion(grpc::ServerContext*, const v1::CheckMotionRequest*,
                           v1::CheckMotionResponse*) override;
  grpc::Status PlanPath(grpc::ServerContext*, const v1::PlanPathRequest*,
                        v1::PlanPathResponse*) override;

 private:
  WorldRegistry* registry_;
  const WorldServiceOptions options_;
};

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_WORLD_SERVICE_H_
