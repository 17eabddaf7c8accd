#include "sim/ring_progress.h"

#include <algorithm>

namespace auvhunt::sim {

RingProgressFilter::RingProgressFilter(const EnvSpec& spec)
    : pursuit_(RingPursuitConfig{}, spec), progress_(spec.num_hunters, 0.0) {}

void RingProgressFilter::Reset() { std::fill(progress_.begin(), progress_.end(), 0.0); }

double RingProgressFilter::Step(int hunter, const ObservationView& view) {
  double& progress = progress_[hunter];
  const RingTeam team = pursuit_.Arrange(view);
  progress =
      pursuit_.StepProgress(progress, pursuit_.MeasureOffSlots(team, view.evader, progress).worst);
  return progress;
}

}  // namespace auvhunt::sim
