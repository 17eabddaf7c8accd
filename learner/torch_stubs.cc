// The torch entry points of the torch-free `auvhunt`: each hands the command
// over to `auvhunt-torch` (learner/torch_handover.h). Linked only into
// `auvhunt`; `auvhunt-torch` and the tests link the real ones.
#include "learner/collective.h"
#include "learner/cpu_threads.h"
#include "learner/group_predictor_factory.h"
#include "learner/team_agent_factory.h"
#include "learner/torch_handover.h"
#include "learner/trainer.h"

namespace auvhunt::learner {

bool TorchLinked() { return false; }

// No torch is loaded here, so there are no torch threads to set.
void SetTorchThreads(int) {}

BlasReport CheckBlas() { HandOverToTorch("timing the BLAS"); }

std::unique_ptr<TeamAgent> MakeTeamAgent(Algorithm algorithm, int, int, const SacConfig&,
                                         const MaddpgConfig&, uint64_t, int) {
  HandOverToTorch(std::string("a ") + AlgorithmName(algorithm) + " agent");
}

absl::StatusOr<std::unique_ptr<GroupPredictor>> MakeGroupPredictor(
    const GroupPredictorConfig& config) {
  if (absl::Status s = config.Validate(); !s.ok()) return s;
  HandOverToTorch("the " + config.kind + " predictor");
}

// `train` hands over at once (HandsOverAtOnce); these only link.
struct Collective::Impl {};
Collective::~Collective() = default;
absl::StatusOr<std::unique_ptr<Collective>> Collective::Join(const CollectiveConfig&) {
  HandOverToTorch("data-parallel training");
}
absl::Status Collective::Broadcast(std::string*) { HandOverToTorch("data-parallel training"); }
absl::StatusOr<std::vector<std::string>> Collective::AllGather(const std::string&) {
  HandOverToTorch("data-parallel training");
}

absl::StatusOr<TrainResult> TrainOnPolicy(sim::BatchedEnv*, sim::BatchedEnv*, const TrainConfig&) {
  HandOverToTorch("training");
}

absl::StatusOr<TrainResult> FinetuneOnPolicy(sim::BatchedEnv*, const std::string&, int,
                                             const TrainConfig&) {
  HandOverToTorch("fine-tuning");
}

}  // namespace auvhunt::learner
