// Acoustic communication delay (docs/model.md#acoustic-links-and-delay): which
// past step of a collaborator's state a hunter sees at step t.
#ifndef AUVHUNT_SIM_DELAY_H_
#define AUVHUNT_SIM_DELAY_H_

namespace auvhunt::sim {

// What a hunter sees before the first packet has arrived (t < latency).
enum class Warmup {
  kTrue,  // true states (age 0): the paper's "global information for the first two steps"
  kHold,  // the start state (age t)
};

// Latency L and update period P_c, in decision steps. Presets: paper (2, 1),
// sample_and_hold (0, 2), acoustic (2, 2). The two lossy-channel fields
// (docs/model.md#acoustic-links-and-delay, beyond the paper) act per packet and
// per link (sim/acoustic_links.h); at their defaults every hunter sees every
// collaborator at the same step.
struct DelayConfig {
  int latency = 2;        // L >= 0
  int update_period = 1;  // P_c >= 1
  Warmup warmup = Warmup::kTrue;
  double loss_probability = 0.0;  // chance that a packet never arrives, [0, 1)
  int extra_latency_max = 0;      // random extra latency, uniform in {0, …, max} steps
};

// True when every link delivers the same step: no loss, no extra latency.
inline bool IsUniform(const DelayConfig& config) {
  return config.loss_probability == 0.0 && config.extra_latency_max == 0;
}

// On a uniform channel, the step whose state a collaborator's newest
// received packet carries at step t: packets are sent at steps s with s % P_c == 0 and arrive at s
// + L. Before the first arrival the warm-up rule applies. Always in [0, t].
int ObservedStep(const DelayConfig& config, int t);

// Age t − ObservedStep(config, t) of that information, in steps.
inline int InformationAge(const DelayConfig& config, int t) { return t - ObservedStep(config, t); }

// The largest age a configuration without loss can produce (the history an
// episode keeps); with loss the age is bounded only by the episode length.
inline int MaxAge(const DelayConfig& config) {
  return config.latency + config.update_period + config.extra_latency_max;
}

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_DELAY_H_
