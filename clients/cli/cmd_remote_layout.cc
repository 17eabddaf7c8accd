// `auvhunt layout validate|show FILE [--server ADDR]`: layouts checked here
// (as `auvhunt validate`), or by a world service when --server is given.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "auvhunt/v1/world.grpc.pb.h"
#include "clients/cli/commands.h"
#include "clients/cli/server_flags.h"
#include "geometry/layout.h"
#include "geometry/scenarios.h"
#include "proto/credentials.h"

namespace auvhunt::cli {
namespace {

int RunLayout(const std::string& action, const std::string& file, const std::string& server,
              const wire::ClientSecurity& security) {
  if (server.empty()) {
    if (action == "validate") return ValidateLayoutFile(file, /*quiet=*/false);
    auto layout = geometry::LoadScenario(file);
    if (!layout.ok()) {
      std::fprintf(stderr, "invalid layout: %s\n", std::string(layout.status().message()).c_str());
      return 1;
    }
    std::printf("%s\n", geometry::LayoutToJson(*layout).c_str());
    return 0;
  }
  std::ifstream in(file);
  if (!in) {
    std::fprintf(stderr, "auvhunt layout: %s: cannot read\n", file.c_str());
    return 2;
  }
  std::stringstream text;
  text << in.rdbuf();
  auto channel = wire::OpenChannel(server, security);
  if (!channel.ok()) {
    std::fprintf(stderr, "auvhunt layout: %s\n", std::string(channel.status().message()).c_str());
    return 2;
  }
  auto stub = v1::WorldService::NewStub(*channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  v1::ValidateLayoutRequest request;
  request.set_layout_json(text.str());
  v1::ValidateLayoutResponse response;
  const grpc::Status status = stub->ValidateLayout(&context, request, &response);
  if (!status.ok()) {
    std::fprintf(stderr, "auvhunt layout: server %s: %s\n", server.c_str(),
                 status.error_message().c_str());
    return 2;
  }
  if (!response.valid()) {
    std::fprintf(stderr, "invalid layout: %s: %s\n", file.c_str(), response.error().c_str());
    return 1;
  }
  if (action == "show") {
    std::printf("%s\n", response.normalized_json().c_str());
  } else {
    std::printf("OK (checked by %s)\n", server.c_str());
  }
  return 0;
}

}  // namespace

void AddRemoteLayoutCommand(CLI::App* app, int* exit_code) {
  auto* layout = app->add_subcommand(
      "layout", "Check or show a layout through a world service, or generate layouts");
  layout->require_subcommand(1);
  AddLayoutGenerateCommand(layout, exit_code);
  AddLayoutFromOctomapCommand(layout, exit_code);
  for (const char* action : {"validate", "show"}) {
    auto file = std::make_shared<std::string>();
    auto server = std::make_shared<std::string>();
    auto* sub = layout->add_subcommand(
        action, std::string(action) == "show"
                    ? "Print the layout with every default filled in (as a world server reads "
                      "it, with --server)"
                    : "Validate a layout file as `auvhunt validate` does, or on a world server "
                      "with --server (exit 1 with the field if bad)");
    sub->add_option("FILE", *file, "layout JSON file")->required();
    sub->add_option("--server", *server,
                    "check on this auvhunt-world instead of here (e.g. 127.0.0.1:50051)");
    auto security = std::make_shared<wire::ClientSecurity>();
    AddServerSecurityFlags(sub, security.get());
    const std::string name = action;
    sub->callback([=]() { *exit_code = RunLayout(name, *file, *server, *security); });
  }
}

}  // namespace auvhunt::cli
