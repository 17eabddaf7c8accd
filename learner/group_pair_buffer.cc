#include "learner/group_pair_buffer.h"

#include <algorithm>
#include <fstream>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "common/check.h"

namespace auvhunt::learner {
namespace {
constexpr char kMagic[8] = {'A', 'U', 'V', 'G', 'P', 'A', 'I', 'R'};
}

GroupPairBuffer::GroupPairBuffer(int capacity, int state_dim)
    : capacity_(capacity), state_dim_(state_dim) {
  AUVHUNT_CHECK(capacity >= 1 && state_dim >= 1);
}

void GroupPairBuffer::Add(const float* state, const float* next_state) {
  const int64_t d = state_dim_;
  if (size_ < capacity_) {
    states_.insert(states_.end(), state, state + d);
    next_states_.insert(next_states_.end(), next_state, next_state + d);
    ++size_;
  } else {
    std::copy_n(state, d, states_.begin() + next_ * d);
    std::copy_n(next_state, d, next_states_.begin() + next_ * d);
  }
  next_ = (next_ + 1) % capacity_;
  ++added_;
}

absl::Status GroupPairBuffer::Save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  if (!out) return absl::InternalError(absl::StrCat(path, ": cannot write"));
  out.write(kMagic, 8);
  const int64_t header[5] = {capacity_, state_dim_, size_, next_, added_};
  out.write(reinterpret_cast<const char*>(header), sizeof header);
  const auto bytes = static_cast<std::streamsize>(size_ * state_dim_ * sizeof(float));
  out.write(reinterpret_cast<const char*>(states_.data()), bytes);
  out.write(reinterpret_cast<const char*>(next_states_.data()), bytes);
  if (!out) return absl::InternalError(absl::StrCat(path, ": write failed"));
  return absl::OkStatus();
}

absl::Status GroupPairBuffer::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot read"));
  char magic[8];
  int64_t header[5];
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(header), sizeof header);
  if (!in || !std::equal(magic, magic + 8, kMagic)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a group pair file"));
  }
  const auto [capacity, state_dim, size, next, added] =
      std::tuple(header[0], header[1], header[2], header[3], header[4]);
  if (state_dim != state_dim_) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": state_dim ", state_dim, " differs from ", state_dim_));
  }
  if (capacity != capacity_) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": capacity ", capacity, " differs from ", capacity_));
  }
  if (size < 0 || size > capacity || next < 0 || next >= capacity || added < size) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": inconsistent counters"));
  }
  std::vector<float> states(size * state_dim), next_states(size * state_dim);
  const auto bytes = static_cast<std::streamsize>(states.size() * sizeof(float));
  in.read(reinterpret_cast<char*>(states.data()), bytes);
  in.read(reinterpret_cast<char*>(next_states.data()), bytes);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(path, ": truncated"));
  states_ = std::move(states);
  next_states_ = std::move(next_states);
  size_ = size;
  next_ = next;
  added_ = added;
  return absl::OkStatus();
}

}  // namespace auvhunt::learner
