// The pairs of consecutive group states that the learned group predictors
// (group_predictor.h) train on: a fixed-capacity ring, oldest overwritten.
// Torch-free; the predictors read the arrays in place.
#ifndef AUVHUNT_LEARNER_GROUP_PAIR_BUFFER_H_
#define AUVHUNT_LEARNER_GROUP_PAIR_BUFFER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace auvhunt::learner {

class GroupPairBuffer {
 public:
  // Room for `capacity` ≥ 1 pairs of `state_dim` ≥ 1 numbers each; memory
  // grows with the pairs stored, up to the capacity.
  GroupPairBuffer(int capacity, int state_dim);

  // Copies one pair (state_dim numbers each), overwriting the oldest when full.
  void Add(const float* state, const float* next_state);

  int64_t size() const { return size_; }          // pairs held now (≤ capacity)
  int64_t total_added() const { return added_; }  // pairs added since creation
  int capacity() const { return capacity_; }
  int state_dim() const { return state_dim_; }
  // [size()][state_dim] each, in slot order (not time order once the ring wraps).
  const float* states() const { return states_.data(); }
  const float* next_states() const { return next_states_.data(); }

  // Binary file: a header with capacity, state_dim and counters, then the
  // arrays. Load: NOT_FOUND when `path` cannot be read, INVALID_ARGUMENT
  // naming the field when the saved state_dim or capacity differ, or the
  // file is not a pair file or is truncated; the buffer is unchanged then.
  absl::Status Save(const std::string& path) const;
  absl::Status Load(const std::string& path);

 private:
  int capacity_, state_dim_;
  int64_t size_ = 0, next_ = 0, added_ = 0;
  std::vector<float> states_, next_states_;
};

}  // namespace auvhunt::learner

#endif  // AUVHUNT_LEARNER_GROUP_PAIR_BUFFER_H_
