#include "learner/torch_handover.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <vector>

namespace auvhunt::learner {
namespace {

// The arguments main was given (argv outlives every caller).
struct HandoverArgs {
  int argc = 0;
  char** argv = nullptr;
};

HandoverArgs& Args() {
  static HandoverArgs args;
  return args;
}

}  // namespace

void SetHandoverArgs(int argc, char** argv) {
  Args().argc = argc;
  Args().argv = argv;
}

std::vector<std::string> HandoverArgv() {
  if (Args().argv == nullptr) return {};
  return std::vector<std::string>(Args().argv, Args().argv + Args().argc);
}

bool HandsOverAtOnce(int argc, char** argv) {
  if (argc < 2) return false;
  const std::string command = argv[1];
  if (command == "train" || command == "predictors") return true;
  if (command != "eval" && command != "compare") return false;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--protocol=finetune") == 0) return true;
    if (std::strcmp(argv[i], "--protocol") == 0 && i + 1 < argc &&
        std::strcmp(argv[i + 1], "finetune") == 0) {
      return true;
    }
  }
  return false;
}

void HandOverToTorch(const std::string& why) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  const std::string target = (self.parent_path() / "auvhunt-torch").string();
  if (error || Args().argv == nullptr || access(target.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "auvhunt: %s needs torch, and %s cannot be run\n", why.c_str(),
                 target.c_str());
    std::exit(2);
  }
  std::fflush(stdout);
  std::fflush(stderr);
  std::vector<char*> argv(Args().argv, Args().argv + Args().argc);
  argv.push_back(nullptr);
  execv(target.c_str(), argv.data());
  std::fprintf(stderr, "auvhunt: %s needs torch, and %s failed to start: %s\n", why.c_str(),
               target.c_str(), std::strerror(errno));
  std::exit(2);
}

}  // namespace auvhunt::learner
