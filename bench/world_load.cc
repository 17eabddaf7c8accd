// world_load: many clients stepping their own worlds on one auvhunt-world at
// once, for the load figure of BENCHMARKS.md (scripts/load.sh runs it against
// a server it starts and adds the server's memory). Each client creates a
// world of --envs envs, resets it and sends --steps unary Step calls with
// random actions; the tool prints the errors, the Step latency percentiles
// over all clients, and the env-steps per second.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "auvhunt/v1/world.grpc.pb.h"
#include "proto/credentials.h"

namespace {

struct LoadConfig {
  std::string server = "127.0.0.1:50051";
  int clients = 16;
  int envs = 16;
  int steps = 2000;
  auvhunt::wire::ClientSecurity security;
};

struct ClientResult {
  std::vector<double> latency_ms;
  int errors = 0;
  std::string first_error;
};

void Note(ClientResult* r, const grpc::Status& s, const char* what) {
  ++r->errors;
  if (r->first_error.empty()) r->first_error = std::string(what) + ": " + s.error_message();
}

ClientResult RunClient(const LoadConfig& config, int index) {
  ClientResult result;
  auto channel = auvhunt::wire::OpenChannel(config.server, config.security);
  if (!channel.ok()) {
    result.errors = 1;
    result.first_error = std::string(channel.status().message());
    return result;
  }
  auto stub = auvhunt::v1::WorldService::NewStub(*channel);
  auvhunt::v1::CreateWorldRequest create;
  create.set_scenario("training");
  create.mutable_config()->set_num_envs(config.envs);
  create.mutable_config()->set_seed(1000 * index);
  create.mutable_config()->set_jitter(true);
  auvhunt::v1::CreateWorldResponse created;
  {
    grpc::ClientContext context;
    const grpc::Status s = stub->CreateWorld(&context, create, &created);
    if (!s.ok()) {
      Note(&result, s, "CreateWorld");
      return result;
    }
  }
  auvhunt::v1::ResetRequest reset;
  reset.set_world_id(created.world_id());
  auvhunt::v1::StepResponse reply;
  {
    grpc::ClientContext context;
    const grpc::Status s = stub->Reset(&context, reset, &reply);
    if (!s.ok()) Note(&result, s, "Reset");
  }
  const int actions = config.envs * created.spec().num_hunters() * 3;
  std::mt19937 rng(index);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  auvhunt::v1::StepRequest step;
  step.set_world_id(created.world_id());
  result.latency_ms.reserve(config.steps);
  for (int t = 0; t < config.steps; ++t) {
    step.clear_actions();
    for (int k = 0; k < actions; ++k) step.add_actions(uniform(rng));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    const auto start = std::chrono::steady_clock::now();
    const grpc::Status s = stub->Step(&context, step, &reply);
    const auto end = std::chrono::steady_clock::now();
    if (!s.ok()) {
      Note(&result, s, "Step");
      continue;
    }
    result.latency_ms.push_back(std::chrono::duration<double, std::milli>(end - start).count());
  }
  auvhunt::v1::DestroyWorldRequest destroy;
  destroy.set_world_id(created.world_id());
  auvhunt::v1::DestroyWorldResponse destroyed;
  grpc::ClientContext context;
  const grpc::Status s = stub->DestroyWorld(&context, destroy, &destroyed);
  if (!s.ok()) Note(&result, s, "DestroyWorld");
  return result;
}

double Percentile(std::vector<double>* values, double q) {
  if (values->empty()) return 0.0;
  const size_t k = std::min(values->size() - 1, static_cast<size_t>(q * values->size()));
  std::nth_element(values->begin(), values->begin() + k, values->end());
  return (*values)[k];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"world_load: concurrent clients stepping their own worlds on one auvhunt-world"};
  LoadConfig config;
  app.add_option("--server", config.server, "auvhunt-world address")->capture_default_str();
  app.add_option("--clients", config.clients, "clients at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_option("--envs", config.envs, "envs of each client's world")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  app.add_option("--steps", config.steps, "Step calls per client")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_option("--tls-ca", config.security.tls_ca_file, "PEM roots of a TLS server");
  app.add_option("--auth-token-file", config.security.auth_token_file, "bearer token file");
  CLI11_PARSE(app, argc, argv);

  std::vector<ClientResult> results(config.clients);
  std::vector<std::thread> threads;
  const auto start = std::chrono::steady_clock::now();
  for (int c = 0; c < config.clients; ++c) {
    threads.emplace_back([&, c] { results[c] = RunClient(config, c); });
  }
  for (auto& t : threads) t.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<double> all;
  int errors = 0;
  std::string first_error;
  for (const auto& r : results) {
    all.insert(all.end(), r.latency_ms.begin(), r.latency_ms.end());
    errors += r.errors;
    if (first_error.empty()) first_error = r.first_error;
  }
  const double steps = static_cast<double>(all.size());
  std::printf(
      "clients %d x envs %d x steps %d: %.0f Step calls in %.1f s, %d errors%s%s\n", config.clients,
      config.envs, config.steps, steps, seconds, errors,
      first_error.empty() ? "" : " (first: ", first_error.empty() ? "" : first_error.c_str());
  if (!first_error.empty()) std::printf(")\n");
  std::printf("Step latency p50 %.2f ms, p99 %.2f ms, max %.2f ms; %.0f env-steps/s\n",
              Percentile(&all, 0.50), Percentile(&all, 0.99), Percentile(&all, 1.0),
              steps * config.envs / seconds);
  return errors == 0 ? 0 : 1;
}
