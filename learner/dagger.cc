#include "learner/dagger.h"

#include <algorithm>

#include "learner/demo_file.h"

namespace auvhunt::learner {

void DaggerLabels(const DaggerConfig& dagger, const sim::BatchStep& step,
                  std::vector<float>* labels) {
  dagger.expert->Act(step, labels);
  for (float& a : *labels) a = std::clamp(a, -kDemoActionLimit, kDemoActionLimit);
}

}  // namespace auvhunt::learner
