#include "server/child_processes.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <future>

#include "absl/strings/str_cat.h"

namespace auvhunt::server {

ChildProcesses::ChildProcesses(double grace_s) : grace_s_(grace_s) {
  thread_ = std::thread([this] { Loop(); });
}

ChildProcesses::~ChildProcesses() {
  {
    absl::MutexLock lock(&mu_);
    stopping_ = true;
    for (const auto& [pid, unused] : running_) kill(pid, SIGTERM);
  }
  cv_.SignalAll();
  thread_.join();
}

absl::StatusOr<pid_t> ChildProcesses::Start(const ChildSpec& spec,
                                            std::function<void(ChildExit)> on_exit) {
  if (spec.argv.empty()) return absl::InvalidArgumentError("argv: empty");
  Request request;
  request.spec = spec;
  request.on_exit = std::move(on_exit);
  absl::MutexLock lock(&mu_);
  if (stopping_) return absl::UnavailableError("the service is stopping");
  pending_.push_back(&request);
  cv_.SignalAll();
  while (!request.done) cv_.Wait(&mu_);
  if (request.pid <= 0) {
    return absl::InternalError(
        absl::StrCat("cannot start ", spec.argv[0], ": ", std::strerror(request.error)));
  }
  return request.pid;
}

bool ChildProcesses::Signal(pid_t pid, int sig) {
  absl::MutexLock lock(&mu_);
  if (running_.count(pid) == 0) return false;
  return kill(pid, sig) == 0;
}

absl::StatusOr<ChildExit> ChildProcesses::RunToEnd(const ChildSpec& spec, double timeout_s) {
  auto ended = std::make_shared<std::promise<ChildExit>>();
  std::future<ChildExit> result = ended->get_future();
  auto pid = Start(spec, [ended](ChildExit e) { ended->set_value(e); });
  if (!pid.ok()) return pid.status();
  if (result.wait_for(std::chrono::duration<double>(timeout_s)) != std::future_status::ready) {
    Signal(*pid, SIGKILL);
    result.wait();
    return absl::DeadlineExceededError(
        absl::StrCat(spec.argv[0], " did not end within ", timeout_s, " s"));
  }
  return result.get();
}

void ChildProcesses::Fork(Request* request) {
  // Everything the child needs is made before fork: after it, only
  // async-signal-safe calls.
  std::vector<char*> argv;
  for (auto& a : request->spec.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  const char* log = request->spec.log_file.empty() ? "/dev/null" : request->spec.log_file.c_str();
  const int fd = open(log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    request->error = errno;
    return;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the service ended meanwhile
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);  // the service's blocked signals are not the child's
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, STDIN_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  request->error = errno;
  close(fd);
  if (pid > 0) {
    request->pid = pid;
    running_[pid] = std::move(request->on_exit);
  }
}

void ChildProcesses::Reap() {
  for (;;) {
    int status = 0;
    pid_t pid;
    std::function<void(ChildExit)> on_exit;
    {
      absl::MutexLock lock(&mu_);
      if (running_.empty()) return;
      pid = waitpid(-1, &status, WNOHANG);
      if (pid <= 0) return;
      auto it = running_.find(pid);
      if (it == running_.end()) continue;
      on_exit = std::move(it->second);
      running_.erase(it);
    }
    ChildExit e;
    if (WIFEXITED(status)) e.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
    if (on_exit) on_exit(e);
  }
}

void ChildProcesses::Loop() {
  using Clock = std::chrono::steady_clock;
  Clock::time_point stop_deadline{};
  bool killed = false;
  for (;;) {
    {
      absl::MutexLock lock(&mu_);
      if (pending_.empty() && !stopping_) cv_.WaitWithTimeout(&mu_, absl::Milliseconds(20));
      while (!pending_.empty()) {
        Request* r = pending_.front();
        pending_.pop_front();
        if (!stopping_) Fork(r);
        r->done = true;
      }
      cv_.SignalAll();
      if (stopping_) {
        if (running_.empty()) return;
        const auto now = Clock::now();
        if (stop_deadline == Clock::time_point{}) {
          stop_deadline = now + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(grace_s_));
        }
        if (!killed && now > stop_deadline) {
          for (const auto& [pid, unused] : running_) kill(pid, SIGKILL);
          killed = true;
        }
      }
    }
    Reap();
  }
}

}  // namespace auvhunt::server
