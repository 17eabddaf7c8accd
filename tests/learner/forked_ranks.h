// Ranks as forked children of a test, for the multi-process learner tests:
// a child runs a body and exits 0 when it returned true.
#ifndef AUVHUNT_TESTS_LEARNER_FORKED_RANKS_H_
#define AUVHUNT_TESTS_LEARNER_FORKED_RANKS_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>

namespace auvhunt::testing {

// Runs `body` in a child process (an escaping exception is printed and
// counts as false); the child's pid.
inline pid_t InChild(const std::function<bool()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    bool ok = false;
    try {
      ok = body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
    }
    std::_Exit(ok ? 0 : 1);
  }
  return pid;
}

// The child's exit status once it ended (128 + signal when killed).
inline int ExitStatus(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace auvhunt::testing

#endif  // AUVHUNT_TESTS_LEARNER_FORKED_RANKS_H_
