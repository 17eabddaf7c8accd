#include "clients/cli/train_ranks.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "clients/cli/stop_signals.h"
#include "learner/run_folder.h"
#include "learner/torch_handover.h"

namespace auvhunt::cli {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void RankFlags::Register(CLI::App* train) {
  train
      ->add_option("--workers", workers,
                   "data-parallel ranks on this machine, one process each (--algo mappo; "
                   "docs/distributed.md): each steps its own envs, gradients are averaged; "
                   "rank R's output goes to OUT/ranks/R.log")
      ->check(CLI::Range(1, 64));
  train->add_option("--rank", ranks.rank,
                    "this process's rank in a run across machines (with --world-size and "
                    "--rendezvous)");
  train->add_option("--world-size", ranks.world_size, "the ranks of the run across machines");
  train->add_option("--rendezvous", ranks.rendezvous,
                    "where the ranks meet: HOST:PORT, the gRPC store rank 0 serves there (give "
                    "it --rendezvous-token-file), or file:PATH on one machine");
  train->add_option("--rendezvous-token-file", token_file,
                    "the run's bearer token (first line): rank 0 accepts only it, every rank "
                    "sends it");
  train->add_option("--rendezvous-tls-cert", tls_cert,
                    "rank 0: PEM certificate the rendezvous store serves TLS with");
  train->add_option("--rendezvous-tls-key", tls_key, "rank 0: PEM key of --rendezvous-tls-cert");
  train->add_option("--rendezvous-tls-ca", tls_ca,
                    "PEM roots the rendezvous store's certificate must chain to");
  train->add_option("--gloo-host", ranks.gloo_host,
                    "the address Gloo's data connections use (default 127.0.0.1; another "
                    "needs --insecure: that traffic is not encrypted)");
  train->add_flag("--insecure", ranks.server.insecure,
                  "allow a rendezvous or Gloo address other machines reach, without TLS "
                  "(a trusted network only)");
  train->add_option("--store-timeout", ranks.store_timeout_s,
                    "seconds a rendezvous may wait for the other ranks (default 300)");
  train->add_option("--collective-timeout", ranks.op_timeout_s,
                    "seconds one all-reduce may wait for the other ranks (default 1800)");
}

const std::vector<std::string>& RankFlags::Names() {
  static const std::vector<std::string> names = {"workers",
                                                 "rank",
                                                 "world-size",
                                                 "rendezvous",
                                                 "rendezvous-token-file",
                                                 "rendezvous-tls-cert",
                                                 "rendezvous-tls-key",
                                                 "rendezvous-tls-ca",
                                                 "gloo-host",
                                                 "insecure",
                                                 "store-timeout",
                                                 "collective-timeout"};
  return names;
}

absl::StatusOr<learner::CollectiveConfig> RankFlags::Resolve() const {
  learner::CollectiveConfig c = ranks;
  if (workers > 1 && (c.world_size > 1 || !c.rendezvous.empty() || c.rank != 0)) {
    return absl::InvalidArgumentError(
        "--workers: not with --rank, --world-size or --rendezvous (it starts its ranks itself)");
  }
  if (c.world_size == 1 && !c.rendezvous.empty()) {
    return absl::InvalidArgumentError("--rendezvous: needs --world-size above 1");
  }
  c.server.auth_token_file = token_file;
  c.client.auth_token_file = token_file;
  c.server.tls_cert_file = tls_cert;
  c.server.tls_key_file = tls_key;
  c.client.tls_ca_file = tls_ca;
  return c;
}

namespace {

// This command's arguments for rank `rank` of `workers`.
std::vector<std::string> RankArgs(int rank, int workers, const std::string& store) {
  std::vector<std::string> in = learner::HandoverArgv(), out;
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] == "--workers") {
      ++i;  // and its value
      continue;
    }
    if (absl::StartsWith(in[i], "--workers=") || in[i] == "--overwrite") continue;
    out.push_back(in[i]);
  }
  for (const std::string& a :
       {std::string("--rank"), std::to_string(rank), std::string("--world-size"),
        std::to_string(workers), std::string("--rendezvous"), "file:" + store}) {
    out.push_back(a);
  }
  return out;
}

// Starts `args` (argv[0] is replaced by this executable) in a child that
// dies with this process, in a process group of its own (a terminal's
// Ctrl-C reaches this process only, which passes the stop on once); rank
// R > 0 writes to `log`. −1 when fork fails.
pid_t StartRank(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = getpid();
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setpgid(0, 0);
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) std::_Exit(1);  // the parent ended before the line above
  if (!log.empty()) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
  }
  execv("/proc/self/exe", argv.data());
  std::fprintf(stderr, "auvhunt train: cannot start a rank: %s\n", std::strerror(errno));
  std::_Exit(127);
}

std::string Ended(int status) {
  if (WIFSIGNALED(status)) return absl::StrCat("was killed by signal ", WTERMSIG(status));
  return absl::StrCat("exited with status ", WEXITSTATUS(status));
}

}  // namespace

int RunWorkers(const RankFlags& flags, const std::string& out, bool resume, bool overwrite) {
  auto folder = learner::PrepareRunFolder(out, resume, overwrite);
  if (!folder.ok()) {
    std::fprintf(stderr, "auvhunt train: %s\n", std::string(folder.status().message()).c_str());
    return 2;
  }
  if (!folder->moved_to.empty()) {
    std::fprintf(stderr, "--overwrite: the run in %s was moved to %s\n", out.c_str(),
                 folder->moved_to.c_str());
  }
  std::error_code ec;
  fs::create_directories(fs::path(out) / "ranks", ec);
  // In the run folder, so that a killed run's store is the next one's to
  // remove: a stale store would hold a dead rank's address.
  const std::string store = (fs::path(out) / "ranks" / "rendezvous.store").string();
  fs::remove(store, ec);
  StopSignals stop;  // passed on to every rank, which checkpoint together
  std::vector<pid_t> pids;
  for (int r = 0; r < flags.workers; ++r) {
    const std::string log =
        r == 0 ? "" : (fs::path(out) / "ranks" / absl::StrCat(r, ".log")).string();
    pids.push_back(StartRank(RankArgs(r, flags.workers, store), log));
    if (pids.back() < 0) {
      std::fprintf(stderr, "auvhunt train: cannot start rank %d: %s\n", r, std::strerror(errno));
      for (pid_t p : pids) {
        if (p > 0) kill(p, SIGKILL);
      }
      for (pid_t p : pids) {
        if (p > 0) waitpid(p, nullptr, 0);
      }
      return 2;
    }
  }
  std::fprintf(stderr, "%d ranks started (rank R > 0 writes to %s/ranks/R.log)\n", flags.workers,
               out.c_str());
  int result = 0, running = flags.workers;
  bool forwarded = false, killed = false;
  Clock::time_point failed_at{};
  while (running > 0) {
    if (stop.requested() && !forwarded) {
      for (pid_t p : pids) {
        if (p > 0) kill(p, SIGTERM);
      }
      forwarded = true;
    }
    for (int r = 0; r < flags.workers; ++r) {
      int status = 0;
      if (pids[r] <= 0 || waitpid(pids[r], &status, WNOHANG) != pids[r]) continue;
      pids[r] = 0;
      --running;
      if (WIFEXITED(status) && WEXITSTATUS(status) == 0) continue;
      std::fprintf(stderr, "auvhunt train: rank %d %s%s\n", r, Ended(status).c_str(),
                   r == 0 ? "" : absl::StrCat(" (its log: ", out, "/ranks/", r, ".log)").c_str());
      if (result == 0) {
        result = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        failed_at = Clock::now();
      }
    }
    if (result != 0 && running > 0 && !killed &&
        Clock::now() - failed_at > std::chrono::duration<double>(flags.rank_exit_grace_s)) {
      killed = true;
      for (int r = 0; r < flags.workers; ++r) {
        if (pids[r] <= 0) continue;
        std::fprintf(stderr, "auvhunt train: rank %d did not stop within %.0f s; killed\n", r,
                     flags.rank_exit_grace_s);
        kill(pids[r], SIGKILL);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  fs::remove(store, ec);
  // After a stop was passed on, a rank that ended on it (its signal, or the
  // others' failed all-reduce) ended the run as asked: rank 0 checkpointed,
  // or the last checkpoint stands.
  if (forwarded && result != 0) {
    std::fprintf(stderr, "auvhunt train: stopped as asked\n");
    return 0;
  }
  return result;
}

}  // namespace auvhunt::cli
