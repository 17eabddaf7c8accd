#include "learner/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "absl/strings/str_cat.h"

namespace auvhunt::learner {

ReplayBuffer::ReplayBuffer(int capacity, int num_hunters, int obs_dim, int global_dim,
                           bool labelled)
    : capacity_(capacity), h_(num_hunters), d_(obs_dim), g_(global_dim), labelled_(labelled) {
  const size_t c = capacity;
  obs_.resize(c * h_ * d_);
  action_.resize(c * h_ * 3);
  reward_.resize(c * h_);
  next_obs_.resize(c * h_ * d_);
  done_.resize(c);
  global_.resize(c * g_);
  next_global_.resize(c * g_);
  if (labelled_) label_.resize(c * h_ * 3);
}

void ReplayBuffer::Add(const sim::BatchStep& before, const std::vector<float>& actions,
                       const sim::BatchStep& after, const std::vector<float>* labels) {
  const size_t n = after.terminated.size();
  const size_t hd = static_cast<size_t>(h_) * d_;
  const bool has_global = g_ > 0 && before.global_state.size() >= n * g_;
  for (size_t k = 0; k < n; ++k) {
    const size_t slot = next_;
    const bool ended = after.terminated[k] || after.truncated[k];
    std::copy_n(before.observation.begin() + k * hd, hd, obs_.begin() + slot * hd);
    std::copy_n(actions.begin() + k * h_ * 3, h_ * 3, action_.begin() + slot * h_ * 3);
    if (labelled_) {
      std::copy_n(labels->begin() + k * h_ * 3, h_ * 3, label_.begin() + slot * h_ * 3);
    }
    std::copy_n(after.reward.begin() + k * h_, h_, reward_.begin() + slot * h_);
    const auto& next = ended ? after.final_observation : after.observation;
    std::copy_n(next.begin() + k * hd, hd, next_obs_.begin() + slot * hd);
    done_[slot] = after.terminated[k] ? 1.0f : 0.0f;
    if (has_global) {
      std::copy_n(before.global_state.begin() + k * g_, g_, global_.begin() + slot * g_);
      const auto& ng = ended ? after.final_global_state : after.global_state;
      std::copy_n(ng.begin() + k * g_, g_, next_global_.begin() + slot * g_);
    }
    next_ = (next_ + 1) % capacity_;
    size_ = std::min<int64_t>(size_ + 1, capacity_);
    ++added_;
  }
}

void ReplayBuffer::Sample(int batch, std::mt19937_64* rng, TransitionBatch* out) const {
  const size_t hd = static_cast<size_t>(h_) * d_;
  out->size = batch;
  out->obs.resize(batch * hd);
  out->action.resize(batch * h_ * 3);
  out->reward.resize(batch * h_);
  out->next_obs.resize(batch * hd);
  out->done.resize(batch);
  out->global.resize(batch * g_);
  out->next_global.resize(batch * g_);
  out->central.clear();
  out->next_central.clear();
  out->demo.clear();
  out->label.resize(labelled_ ? batch * h_ * 3 : 0);
  std::uniform_int_distribution<int64_t> pick(0, size_ - 1);
  for (int b = 0; b < batch; ++b) {
    const size_t i = pick(*rng);
    std::copy_n(obs_.begin() + i * hd, hd, out->obs.begin() + b * hd);
    std::copy_n(action_.begin() + i * h_ * 3, h_ * 3, out->action.begin() + b * h_ * 3);
    std::copy_n(reward_.begin() + i * h_, h_, out->reward.begin() + b * h_);
    std::copy_n(next_obs_.begin() + i * hd, hd, out->next_obs.begin() + b * hd);
    out->done[b] = done_[i];
    std::copy_n(global_.begin() + i * g_, g_, out->global.begin() + b * g_);
    std::copy_n(next_global_.begin() + i * g_, g_, out->next_global.begin() + b * g_);
    if (labelled_) {
      std::copy_n(label_.begin() + i * h_ * 3, h_ * 3, out->label.begin() + b * h_ * 3);
    }
  }
}

void AppendBatch(const TransitionBatch& more, TransitionBatch* batch) {
  auto append = [](const std::vector<float>& from, std::vector<float>* to) {
    to->insert(to->end(), from.begin(), from.end());
  };
  append(more.obs, &batch->obs);
  append(more.action, &batch->action);
  append(more.reward, &batch->reward);
  append(more.next_obs, &batch->next_obs);
  append(more.done, &batch->done);
  append(more.global, &batch->global);
  append(more.next_global, &batch->next_global);
  append(more.central, &batch->central);
  append(more.next_central, &batch->next_central);
  append(more.demo, &batch->demo);
  append(more.label, &batch->label);
  batch->size += more.size;
}

namespace {
constexpr char kMagic[8] = {'A', 'U', 'V', 'R', 'B', 'U', 'F', '1'};
}

absl::Status ReplayBuffer::Save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  if (!out) return absl::InternalError(absl::StrCat(path, ": cannot write"));
  out.write(kMagic, 8);
  const int64_t header[8] = {capacity_, h_, d_, g_, size_, next_, added_, labelled_ ? 1 : 0};
  out.write(reinterpret_cast<const char*>(header), sizeof header);
  const int64_t used = size_;
  auto write = [&](const std::vector<float>& v, int64_t per) {
    out.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(used * per * sizeof(float)));
  };
  // The ring fills from slot 0, so the first `size_` slots hold every entry.
  write(obs_, h_ * d_);
  write(action_, h_ * 3);
  write(reward_, h_);
  write(next_obs_, h_ * d_);
  write(done_, 1);
  write(global_, g_);
  write(next_global_, g_);
  if (labelled_) write(label_, h_ * 3);
  if (!out) return absl::InternalError(absl::StrCat(path, ": write failed"));
  return absl::OkStatus();
}

absl::Status ReplayBuffer::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot read"));
  char magic[8];
  int64_t header[8];
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(header), sizeof header);
  if (!in || !std::equal(magic, magic + 8, kMagic)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a replay buffer file"));
  }
  if (header[1] != h_ || header[2] != d_ || header[3] != g_) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": shapes differ (hunters ", header[1],
                                                   ", obs ", header[2], ", global ", header[3],
                                                   " vs ", h_, ", ", d_, ", ", g_, ")"));
  }
  if ((header[7] != 0) != labelled_) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, header[7] != 0 ? ": rows hold expert labels, this buffer's do not"
                                          : ": rows hold no expert labels, this buffer's do"));
  }
  if (header[0] != capacity_) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": capacity ", header[0], " differs from ", capacity_));
  }
  const int64_t size = header[4], next = header[5], added = header[6];
  if (size < 0 || size > capacity_ || next < 0 || next >= std::max<int64_t>(capacity_, 1) ||
      added < size) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": corrupt header: size ", size, ", next ",
                                                   next, ", added ", added, " in a buffer of ",
                                                   capacity_));
  }
  // The file must hold exactly the rows its header declares, checked before
  // anything is read or changed.
  const int64_t floats_per_row = 2 * h_ * d_ + h_ * 3 + h_ + 1 + 2 * g_ + (labelled_ ? h_ * 3 : 0);
  const uint64_t expected = 8 + sizeof header + static_cast<uint64_t>(size) * floats_per_row * 4;
  std::error_code ec;
  const uint64_t actual = std::filesystem::file_size(path, ec);
  if (ec || actual != expected) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": holds ", actual, " bytes, its header ",
                                                   "declares ", expected,
                                                   " (truncated or corrupt)"));
  }
  size_ = size;
  next_ = next;
  added_ = added;
  auto read = [&](std::vector<float>& v, int64_t per) {
    in.read(reinterpret_cast<char*>(v.data()),
            static_cast<std::streamsize>(size_ * per * sizeof(float)));
  };
  read(obs_, h_ * d_);
  read(action_, h_ * 3);
  read(reward_, h_);
  read(next_obs_, h_ * d_);
  read(done_, 1);
  read(global_, g_);
  read(next_global_, g_);
  if (labelled_) read(label_, h_ * 3);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(path, ": truncated"));
  return absl::OkStatus();
}

void ReplayBuffer::ObservationMoments(std::vector<float>* mean, std::vector<float>* std) const {
  mean->clear();
  std->clear();
  if (size_ == 0) return;
  std::vector<double> sum(d_, 0.0), squares(d_, 0.0);
  const int64_t vectors = size_ * h_;
  for (int64_t v = 0; v < vectors; ++v) {
    const float* o = obs_.data() + v * d_;
    for (int k = 0; k < d_; ++k) {
      sum[k] += o[k];
      squares[k] += static_cast<double>(o[k]) * o[k];
    }
  }
  for (int k = 0; k < d_; ++k) {
    const double m = sum[k] / vectors;
    mean->push_back(static_cast<float>(m));
    std->push_back(static_cast<float>(std::sqrt(std::max(0.0, squares[k] / vectors - m * m))));
  }
}

}  // namespace auvhunt::learner
