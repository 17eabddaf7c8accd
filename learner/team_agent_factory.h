// Makes the team agent of an algorithm (learner/team_agent.h); it knows the
// agents, so the interface does not.
#ifndef AUVHUNT_LEARNER_TEAM_AGENT_FACTORY_H_
#define AUVHUNT_LEARNER_TEAM_AGENT_FACTORY_H_

#include <cstdint>
#include <memory>

#include "learner/algorithm.h"
#include "learner/maddpg_config.h"
#include "learner/sac_config.h"
#include "learner/team_agent.h"

namespace auvhunt::learner {

// The off-policy agent `algorithm` trains with: MaddpgAgent for maddpg,
// SacAgent for the SAC family (sac, sac-oracle, s4ac); null for an on-policy
// algorithm (TrainOnPolicy makes its own). `central_dim` sizes the global
// state of the critics that read it (NeedsCentralState).
std::unique_ptr<TeamAgent> MakeTeamAgent(Algorithm algorithm, int num_hunters, int obs_dim,
                                         const SacConfig& networks, const MaddpgConfig& maddpg,
                                         uint64_t seed, int central_dim);

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_TEAM_AGENT_FACTORY_H_
