#include "learner/team_agent_factory.h"

#include "learner/maddpg_agent.h"
#include "learner/sac_agent.h"

namespace auvhunt::learner {

std::unique_ptr<TeamAgent> MakeTeamAgent(Algorithm algorithm, int num_hunters, int obs_dim,
                                         const SacConfig& networks, const MaddpgConfig& maddpg,
                                         uint64_t seed, int central_dim) {
  switch (LearnerOf(algorithm)) {
    case Learner::kMaddpg:
      return std::make_unique<MaddpgAgent>(num_hunters, obs_dim, networks, maddpg, seed,
                                           central_dim);
    case Learner::kSac:
      return std::make_unique<SacAgent>(num_hunters, obs_dim, networks, seed, central_dim);
    case Learner::kMappo:
      break;  // on-policy: MappoAgent, made by TrainOnPolicy
  }
  return nullptr;
}

}  // namespace auvhunt::learner
