#include "sim/delay.h"

namespace auvhunt::sim {

int ObservedStep(const DelayConfig& config, int t) {
  const int sent_by = t - config.latency;  // newest send step that has arrived
  if (sent_by < 0) return config.warmup == Warmup::kTrue ? t : 0;
  return (sent_by / config.update_period) * config.update_period;
}

}  // namespace auvhunt::sim
