// Child processes of a service: started from one long-lived thread, so that
// each dies with the service (Linux's parent-death signal belongs to the
// thread that forked), reaped there, and reported through a callback.
#ifndef AUVHUNT_SERVER_CHILD_PROCESSES_H_
#define AUVHUNT_SERVER_CHILD_PROCESSES_H_

#include <sys/types.h>

#include <deque>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"

namespace auvhunt::server {

// How a child ended.
struct ChildExit {
  int exit_code = -1;  // its exit status, or −1 when a signal ended it
  int signal = 0;      // the signal that ended it (0 = it exited)
  bool ok() const { return exit_code == 0; }
};

// What to start.
struct ChildSpec {
  std::vector<std::string> argv;  // argv[0] is the executable's path
  std::string log_file;           // stdout and stderr, appended ("" = /dev/null)
};

// Starts and reaps children. A child gets SIGKILL when the service process
// ends, however it ends; the destructor sends SIGTERM to the children still
// running, waits up to `grace_s`, then SIGKILLs them.
class ChildProcesses {
 public:
  explicit ChildProcesses(double grace_s = 30.0);
  ~ChildProcesses();
  ChildProcesses(const ChildProcesses&) = delete;
  ChildProcesses& operator=(const ChildProcesses&) = delete;

  // Starts `spec`; `on_exit` is called once, from the reaping thread, when
  // the child ends (it must not call back into this object's Start). The
  // child's pid, or INTERNAL when it could not be started.
  absl::StatusOr<pid_t> Start(const ChildSpec& spec, std::function<void(ChildExit)> on_exit);

  // Sends `sig` to a running child; false when it is not (any longer) ours.
  bool Signal(pid_t pid, int sig);

  // Runs `spec` to its end, at most `timeout_s` (then SIGKILL): its exit.
  absl::StatusOr<ChildExit> RunToEnd(const ChildSpec& spec, double timeout_s);

 private:
  struct Request {
    ChildSpec spec;
    std::function<void(ChildExit)> on_exit;
    pid_t pid = 0;
    bool done = false;
    int error = 0;
  };
  void Loop() ABSL_LOCKS_EXCLUDED(mu_);
  void Fork(Request* request) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);
  void Reap() ABSL_LOCKS_EXCLUDED(mu_);

  const double grace_s_;
  absl::Mutex mu_;
  absl::CondVar cv_;  // a request was queued or forked, or the object is going
  std::deque<Request*> pending_ ABSL_GUARDED_BY(mu_);
  std::map<pid_t, std::function<void(ChildExit)>> running_ ABSL_GUARDED_BY(mu_);
  bool stopping_ ABSL_GUARDED_BY(mu_) = false;
  std::thread thread_;
};

}  // namespace auvhunt::server

#endif  // AUVHUNT_SERVER_CHILD_PROCESSES_H_
