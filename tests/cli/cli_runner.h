// Running `auvhunt` as a user does, for the command-line tests: its exit
// status and output, and where a run folder's newest checkpoint is.
#ifndef AUVHUNT_TESTS_CLI_CLI_RUNNER_H_
#define AUVHUNT_TESTS_CLI_CLI_RUNNER_H_

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace auvhunt {

struct Result {
  int exit_code = -1;
  bool signalled = false;
  std::string output;  // stdout and stderr
};

// The bin folder the tests run (AUVHUNT_BIN_DIR, else build/bin).
inline std::string BinDir() {
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  return dir ? dir : "build/bin";
}

// Runs `auvhunt ARGS` through the shell to its end.
inline Result RunCli(const std::string& args) {
  const std::string cmd = BinDir() + "/auvhunt " + args + " 2>&1";
  Result r;
  std::FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.output += buf;
  const int status = pclose(p);
  r.signalled = WIFSIGNALED(status);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

// The newest checkpoint folder of a training run folder.
inline std::string LatestCheckpoint(const std::string& run) {
  std::ifstream latest(run + "/latest");
  std::string name;
  std::getline(latest, name);
  return run + "/checkpoints/" + name;
}

}  // namespace auvhunt

#endif  // AUVHUNT_TESTS_CLI_CLI_RUNNER_H_
