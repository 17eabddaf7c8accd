// SIGTERM and SIGINT turned into a request to stop, for commands that stop
// cleanly (`auvhunt train` checkpoints, then exits).
#ifndef AUVHUNT_CLIENTS_CLI_STOP_SIGNALS_H_
#define AUVHUNT_CLIENTS_CLI_STOP_SIGNALS_H_

#include <signal.h>

namespace auvhunt::cli {

// While it lives, the first SIGTERM or SIGINT no longer ends the process: it
// sets requested(); a second one ends it as usual. The destructor puts the
// earlier handlers back. One at a time per process (a signal handler has
// only process-wide state to write to).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // True once SIGTERM or SIGINT arrived.
  bool requested() const;

 private:
  struct sigaction previous_term_ {
  }, previous_int_{};
};

}  // namespace auvhunt::cli

#endif  // AUVHUNT_CLIENTS_CLI_STOP_SIGNALS_H_
