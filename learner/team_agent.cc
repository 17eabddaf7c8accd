#include "learner/team_agent.h"

#include "learner/maddpg_agent.h"
#include "learner/sac_agent.h"

namespace auvhunt::learner {

std::unique_ptr<TeamAgent> MakeTeamAgent(const std::string& algorithm, int num_hunters, int obs_dim,
                                         const SacConfig& networks, const MaddpgConfig& maddpg,
                                         uint64_t seed, int central_dim) {
  if (algorithm == "maddpg") {
    return std::make_unique<MaddpgAgent>(num_hunters, obs_dim, networks, maddpg, seed, central_dim);
  }
  return std::make_unique<SacAgent>(num_hunters, obs_dim, networks, seed, central_dim);
}

}  // namespace auvhunt::learner
