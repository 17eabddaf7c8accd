// Packet delivery on every directed acoustic link of one episode
// (docs/model.md#acoustic-links-and-delay, with the lossy channel's loss and
// jitter). Collaborator j's state of step s (s on the P_c grid) is sent to each
// hunter i ≠ j and, unless it is lost (probability loss_probability, per packet
// and link), arrives at step s + L + x, x uniform in {0, …, extra_latency_max}.
// Hunter i holds the newest packet (by send step) that has arrived. Before step
// L the warm-up rule applies; afterwards a link that has received nothing holds
// step 0, the start state every vehicle knows before the mission.
//
// With IsUniform(config) this is exactly ObservedStep(config, t) for every
// link and draws nothing.
#ifndef AUVHUNT_SIM_ACOUSTIC_LINKS_H_
#define AUVHUNT_SIM_ACOUSTIC_LINKS_H_

#include <cstdint>
#include <random>
#include <vector>

#include "sim/delay.h"

namespace auvhunt::sim {

class AcousticLinks {
 public:
  // `config` must be valid (EpisodeConfig::Validate).
  AcousticLinks(const DelayConfig& config, int num_hunters);

  // Starts an episode at step 0: nothing in flight, losses and extra
  // latencies drawn from `seed` (a stream of their own).
  void Reset(uint64_t seed);

  // Step t (the previous one + 1) has happened: sends its packets and
  // delivers every packet due by t.
  void Advance();

  // The step whose state `receiver` holds of `sender` now, in [0, t].
  int ObservedStep(int receiver, int sender) const;

  int t() const { return t_; }

 private:
  struct InFlight {
    int sent;
    int arrives;
  };
  void Send();
  void Deliver();
  int Link(int receiver, int sender) const { return receiver * num_hunters_ + sender; }

  DelayConfig config_;
  int num_hunters_;
  int t_ = 0;
  std::mt19937_64 rng_;
  std::vector<int> newest_;                   // per link: newest send step arrived (−1 none)
  std::vector<std::vector<InFlight>> queue_;  // per link: packets on their way
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_ACOUSTIC_LINKS_H_
