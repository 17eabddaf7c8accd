// Starts a real auvhunt-world on a loopback port for a test and stops it.
#ifndef AUVHUNT_TESTS_SERVER_SERVER_PROCESS_H_
#define AUVHUNT_TESTS_SERVER_SERVER_PROCESS_H_

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

namespace auvhunt::testing {

// The built auvhunt-world binary (AUVHUNT_BIN_DIR is set by CTest).
inline std::string WorldBinary() {
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  return std::string(dir != nullptr ? dir : "build/bin") + "/auvhunt-world";
}

// The built auvhunt-learner binary.
inline std::string LearnerBinary() {
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  return std::string(dir != nullptr ? dir : "build/bin") + "/auvhunt-learner";
}

class ServerProcess {
 public:
  // Starts auvhunt-world on 127.0.0.1:`port` (0 = a free port) with extra
  // flags and waits for its "listening on" line. port() is 0 if it failed.
  explicit ServerProcess(int port = 0, std::vector<std::string> flags = {})
      : ServerProcess(WorldBinary(), port, std::move(flags)) {}
  // The same for another server binary (auvhunt-learner).
  ServerProcess(const std::string& binary, int port, std::vector<std::string> flags) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      close(fds[1]);
      std::vector<std::string> args = {binary, "--listen", "127.0.0.1:" + std::to_string(port)};
      args.insert(args.end(), flags.begin(), flags.end());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(fds[1]);
    std::FILE* out = fdopen(fds[0], "r");
    char line[256];
    if (out != nullptr && std::fgets(line, sizeof line, out) != nullptr) {
      const std::string s(line);
      const auto colon = s.rfind(':');
      if (s.find("listening on") != std::string::npos && colon != std::string::npos) {
        port_ = std::atoi(s.c_str() + colon + 1);
      }
    }
    out_ = out;
  }
  ~ServerProcess() { Stop(); }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

  // SIGTERM, then SIGKILL after 10 s. Returns the exit status (or -1).
  int Stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 100; ++i) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        if (out_ != nullptr) std::fclose(out_);
        out_ = nullptr;
        return status;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    pid_ = -1;
    if (out_ != nullptr) std::fclose(out_);
    out_ = nullptr;
    return -1;
  }
  // Ends the server at once, as a crash would.
  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
    if (out_ != nullptr) std::fclose(out_);
    out_ = nullptr;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::FILE* out_ = nullptr;
};

}  // namespace auvhunt::testing

#endif  // AUVHUNT_TESTS_SERVER_SERVER_PROCESS_H_
