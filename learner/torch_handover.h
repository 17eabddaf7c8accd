// Torch only where it is needed: `auvhunt` links no libtorch, and hands a
// command over to `auvhunt-torch` (the same commands, linked with libtorch,
// beside it in bin/) the first time it needs torch. The process is replaced
// (execv) with the same arguments, so the command starts again there and
// does all its work in one process; what was printed before stays printed.
// `train` and `predictors`, which always need torch, are handed over before
// they start (HandsOverAtOnce). The torch entry points the torch-free
// learner calls (MakeTeamAgent, MakeGroupPredictor, TrainOnPolicy,
// FinetuneOnPolicy, CheckBlas) hand over in `auvhunt` and are the real ones
// in `auvhunt-torch` (docs/architecture.md#torch-only-where-it-is-needed).
#ifndef AUVHUNT_LEARNER_TORCH_HANDOVER_H_
#define AUVHUNT_LEARNER_TORCH_HANDOVER_H_

#include <string>
#include <vector>

namespace auvhunt::learner {

// Keeps the command's arguments for a handover. Call first in main.
void SetHandoverArgs(int argc, char** argv);

// The arguments SetHandoverArgs kept (argv[0] first; empty before it).
std::vector<std::string> HandoverArgv();

// True when this process links libtorch (`auvhunt-torch`, the tests).
bool TorchLinked();

// True for a command that needs torch from its start: `train`, `predictors`,
// and `eval` / `compare` with `--protocol finetune`.
bool HandsOverAtOnce(int argc, char** argv);

// Replaces the process with bin/auvhunt-torch and the same arguments; `why`
// is said when that is impossible (then the process exits 2).
[[noreturn]] void HandOverToTorch(const std::string& why);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TORCH_HANDOVER_H_
