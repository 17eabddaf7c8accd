// libFuzzer harness: the proto -> core conversions of proto/wire.h. The
// first byte picks the message, the rest is its wire bytes:
//   0  WorldConfig -> ConfigFromProto (a config it accepts must validate)
//   1  StepResponse -> FromProto (what a client reads from a server)
//   2  EnvSpec -> FromProto
#include <cstddef>
#include <cstdint>
#include <string>

#include "geometry/scenarios.h"
#include "proto/wire.h"

namespace {

const auvhunt::geometry::Layout& Training() {
  static const auto* layout =
      new auvhunt::geometry::Layout(*auvhunt::geometry::LoadScenario("training"));
  return *layout;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace auvhunt;
  if (size == 0) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0: {
      v1::WorldConfig proto;
      if (!proto.ParseFromString(bytes)) return 0;
      geometry::Layout layout = Training();
      auto config = wire::ConfigFromProto(proto, &layout);
      if (config.ok() && !config->Validate().ok()) __builtin_trap();
      if (config.ok()) {
        v1::WorldConfig back;
        wire::ConfigToProto(*config, &back);
      }
      break;
    }
    case 1: {
      v1::StepResponse proto;
      if (!proto.ParseFromString(bytes)) return 0;
      sim::BatchStep step;
      wire::FromProto(proto, &step).IgnoreError();
      break;
    }
    default: {
      v1::EnvSpec proto;
      if (!proto.ParseFromString(bytes)) return 0;
      const sim::EnvSpec spec = wire::FromProto(proto);
      (void)spec;
      break;
    }
  }
  return 0;
}
