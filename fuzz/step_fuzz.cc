// libFuzzer harness: the world service's request handling, called in
// process on one prebuilt world (training, one env, reused across inputs).
// The first byte picks the call, the rest is the request's wire bytes; an
// empty world_id is the prebuilt world's:
//   0 Step   1 Reset   2 GetTrajectory   3 GetSpec
// Every reply must be an OK with the arrays its shape declares, or an error.
#include <grpcpp/grpcpp.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "geometry/scenarios.h"
#include "proto/wire.h"
#include "server/world_registry.h"
#include "server/world_service.h"

namespace {

struct Fixture {
  Fixture() : service(&registry) {
    auvhunt::sim::BatchConfig config;
    config.num_envs = 1;
    config.keep_trajectories = 2;
    config.episode.max_steps = 40;
    auto world = registry.Create(*auvhunt::geometry::LoadScenario("training"), config);
    if (!world.ok()) __builtin_trap();
    id = (*world)->id();
    auvhunt::v1::ResetRequest reset;
    reset.set_world_id(id);
    auvhunt::v1::StepResponse out;
    grpc::ServerContext context;
    if (!service.Reset(&context, &reset, &out).ok()) __builtin_trap();
  }
  auvhunt::server::WorldRegistry registry;
  auvhunt::server::WorldServiceImpl service;
  std::string id;
};

// Traps unless `out` holds the arrays its own shape declares.
void CheckShape(const auvhunt::v1::StepResponse& out) {
  auvhunt::sim::BatchStep step;
  if (!auvhunt::wire::FromProto(out, &step).ok()) __builtin_trap();
}

template <typename Request>
bool Parse(const std::string& bytes, const std::string& id, Request* request) {
  if (!request->ParseFromString(bytes)) return false;
  if (request->world_id().empty()) request->set_world_id(id);
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace auvhunt;
  static Fixture* fixture = new Fixture();
  if (size == 0) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  grpc::ServerContext context;
  switch (data[0] % 4) {
    case 0: {
      v1::StepRequest request;
      if (!Parse(bytes, fixture->id, &request)) return 0;
      v1::StepResponse out;
      if (fixture->service.Step(&context, &request, &out).ok()) CheckShape(out);
      break;
    }
    case 1: {
      v1::ResetRequest request;
      if (!Parse(bytes, fixture->id, &request)) return 0;
      v1::StepResponse out;
      if (fixture->service.Reset(&context, &request, &out).ok()) CheckShape(out);
      break;
    }
    case 2: {
      v1::GetTrajectoryRequest request;
      if (!Parse(bytes, fixture->id, &request)) return 0;
      v1::GetTrajectoryResponse out;
      fixture->service.GetTrajectory(&context, &request, &out).ok();
      break;
    }
    default: {
      v1::GetSpecRequest request;
      if (!Parse(bytes, fixture->id, &request)) return 0;
      v1::GetSpecResponse out;
      fixture->service.GetSpec(&context, &request, &out).ok();
      break;
    }
  }
  return 0;
}
