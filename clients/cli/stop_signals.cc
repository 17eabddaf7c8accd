#include "clients/cli/stop_signals.h"

#include <atomic>

namespace auvhunt::cli {
namespace {

// The one piece of process-wide state a signal handler may write: whether a
// stop was asked for. Lock-free, so async-signal-safe.
std::atomic<int> stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

void OnStopSignal(int sig) {
  if (stop_signal.exchange(sig) != 0) {
    // The second signal: end as if no handler were installed.
    signal(sig, SIG_DFL);
    raise(sig);
  }
}

}  // namespace

StopSignals::StopSignals() {
  stop_signal = 0;
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &action, &previous_term_);
  sigaction(SIGINT, &action, &previous_int_);
}

StopSignals::~StopSignals() {
  sigaction(SIGTERM, &previous_term_, nullptr);
  sigaction(SIGINT, &previous_int_, nullptr);
}

bool StopSignals::requested() const { return stop_signal.load() != 0; }

}  // namespace auvhunt::cli
