// `auvhunt layout validate|show FILE --server ADDR`: layouts checked by a
// world service (the same rules as `auvhunt validate`, applied remotely).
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
#include "proto/credentials.h"

namespace auvhunt::cli {
namespace {

int RunLayout(const std::string& action, const std::string& file, const std::string& server,
              const wire::ClientSecurity& security) {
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
    auto server = std::make_shared<std::string>("127.0.0.1:50051");
    auto* sub = layout->add_subcommand(
        action, std::string(action) == "show"
                    ? "Print the layout with every default filled in, as the server reads it"
                    : "Validate a layout file on the server (exit 1 with the field if bad)");
    sub->add_option("FILE", *file, "layout JSON file")->required();
    sub->add_option("--server", *server, "auvhunt-world address")->capture_default_str();
    auto security = std::make_shared<wire::ClientSecurity>();
    AddServerSecurityFlags(sub, security.get());
    const std::string name = action;
    sub->callback([=]() { *exit_code = RunLayout(name, *file, *server, *security); });
  }
}

}  // namespace auvhunt::cli
