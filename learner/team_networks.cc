#include "learner/team_networks.h"

#include <cmath>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "common/check.h"

namespace auvhunt::learner {

EnsembleLinearImpl::EnsembleLinearImpl(int members, int in, int out, at::Generator rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  weight =
      register_parameter("weight", torch::empty({members, in, out}).uniform_(-bound, bound, rng));
  bias = register_parameter("bias", torch::empty({members, 1, out}).uniform_(-bound, bound, rng));
}

EnsembleMlpImpl::EnsembleMlpImpl(int members, int in, int hidden, int out, at::Generator rng,
                                 bool layer_norm)
    : l1(register_module("l1", EnsembleLinear(members, in, hidden, rng))),
      l2(register_module("l2", EnsembleLinear(members, hidden, hidden, rng))),
      l3(register_module("l3", EnsembleLinear(members, hidden, out, rng))),
      layer_norm(layer_norm) {
  if (!layer_norm) return;
  for (int k = 0; k < 2; ++k) {
    gain[k] =
        register_parameter(absl::StrCat("ln", k + 1, "_gain"), torch::ones({members, 1, hidden}));
    shift[k] =
        register_parameter(absl::StrCat("ln", k + 1, "_bias"), torch::zeros({members, 1, hidden}));
  }
}

torch::Tensor EnsembleMlpImpl::Normalize(const torch::Tensor& x, int k) {
  if (!layer_norm) return x;
  // The fused kernel normalises; the per-member gain and bias follow.
  return torch::addcmul(shift[k], torch::layer_norm(x, {x.size(-1)}), gain[k]);
}

torch::Tensor EnsembleMlpImpl::forward(torch::Tensor x) {
  x = torch::relu(Normalize(l1->forward(x), 0));
  x = torch::relu(Normalize(l2->forward(x), 1));
  return l3->forward(x);
}

TeamMlpImpl::TeamMlpImpl(NetworkLayout layout, int hunters, int in, int hidden, int out,
                         at::Generator rng, bool layer_norm)
    : layout(layout), hunters(hunters) {
  if (layout == NetworkLayout::kLoop) {
    for (int i = 0; i < hunters; ++i) {
      loop.push_back(
          register_module(absl::StrCat("h", i), EnsembleMlp(1, in, hidden, out, rng, layer_norm)));
    }
  } else {
    net = register_module("net", EnsembleMlp(layout == NetworkLayout::kShared ? 1 : hunters, in,
                                             hidden, out, rng, layer_norm));
  }
}

torch::Tensor TeamMlpImpl::forward(const torch::Tensor& x) {
  switch (layout) {
    case NetworkLayout::kEnsemble:
      return net->forward(x);
    case NetworkLayout::kShared: {
      const auto h = x.size(0), b = x.size(1);
      return net->forward(x.reshape({1, h * b, x.size(2)})).reshape({h, b, -1});
    }
    case NetworkLayout::kLoop: {
      std::vector<torch::Tensor> outs;
      for (int i = 0; i < hunters; ++i) outs.push_back(loop[i]->forward(x.slice(0, i, i + 1)));
      return torch::cat(outs, 0);
    }
  }
  return x;
}

std::vector<EnsembleMlp> TeamMlpImpl::members() const {
  return layout == NetworkLayout::kLoop ? loop : std::vector<EnsembleMlp>{net};
}

CriticInputs::CriticInputs(CriticInput kind, int hunters, int obs_dim, int central_dim)
    : kind_(kind), h_(hunters) {
  AUVHUNT_CHECK(!NeedsCentralState(kind) || central_dim > 0);
  const int c = NeedsCentralState(kind) ? central_dim : 0;
  switch (kind) {
    case CriticInput::kIndependent:
      size_ = obs_dim + 3;
      break;
    case CriticInput::kPaper:
      size_ = obs_dim + 3 * hunters;
      break;
    case CriticInput::kCentral:
      size_ = c + obs_dim + 3 * hunters;
      break;
    case CriticInput::kJoint:
      size_ = (obs_dim + 3) * hunters;
      break;
    case CriticInput::kGlobal:
      size_ = c + 3 * hunters;
      break;
  }
  std::vector<int64_t> idx;
  for (int i = 0; i < h_; ++i)
    for (int k = 0; k < h_; ++k) idx.push_back((i + k) % h_);
  cyclic_ = torch::tensor(idx).reshape({h_, 1, h_, 1});
}

torch::Tensor CriticInputs::Cyclic(const torch::Tensor& x) const {
  const auto b = x.size(0), k = x.size(2);
  return x.unsqueeze(0)
      .expand({h_, b, h_, k})
      .gather(2, cyclic_.expand({h_, b, h_, k}))
      .reshape({h_, b, h_ * k});
}

torch::Tensor CriticInputs::Of(const torch::Tensor& obs, const torch::Tensor& own,
                               const torch::Tensor& others, const torch::Tensor& central) const {
  if (kind_ == CriticInput::kIndependent) return torch::cat({obs, own}, 2);
  const auto b = obs.size(1);
  // joint[i, :, j, :] = own[i] where j == i, else others[:, j]; then cyclic from i.
  const auto eye = torch::eye(h_).reshape({h_, 1, h_, 1});
  auto joint = others.unsqueeze(0).expand({h_, b, h_, 3}) * (1 - eye) + own.unsqueeze(2) * eye;
  joint = joint.gather(2, cyclic_.expand({h_, b, h_, 3})).reshape({h_, b, 3 * h_});
  switch (kind_) {
    case CriticInput::kCentral:
      return torch::cat({central, obs, joint}, 2);
    case CriticInput::kJoint:
      return torch::cat({Cyclic(obs.permute({1, 0, 2})), joint}, 2);
    case CriticInput::kGlobal:
      return torch::cat({central, joint}, 2);
    default:
      return torch::cat({obs, joint}, 2);
  }
}

ActorInput::ActorInput(int obs_dim)
    : obs_dim(obs_dim), shift(torch::zeros({1, 1, obs_dim})), scale(torch::ones({1, 1, obs_dim})) {}

void ActorInput::Set(const std::vector<float>& mean, const std::vector<float>& factor) {
  AUVHUNT_CHECK(static_cast<int>(mean.size()) == obs_dim &&
                static_cast<int>(factor.size()) == obs_dim);
  shift = torch::tensor(mean).reshape({1, 1, obs_dim});
  scale = torch::tensor(factor).reshape({1, 1, obs_dim});
}

void ActorInput::Save(const std::string& path) const {
  torch::save(torch::cat({shift, scale}, 0), path);
}

absl::Status ActorInput::Load(const std::string& path) {
  torch::Tensor input;
  torch::load(input, path);
  if (input.sizes() != torch::IntArrayRef({2, 1, obs_dim})) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not the actors' input size"));
  }
  shift = input.slice(0, 0, 1).clone();
  scale = input.slice(0, 1, 2).clone();
  return absl::OkStatus();
}

torch::Tensor HunterMajor(const std::vector<float>& rows, int64_t b, int64_t h, int64_t k) {
  return torch::from_blob(const_cast<float*>(rows.data()), {b, h, k})
      .permute({1, 0, 2})
      .contiguous();
}

void CopyParameters(const TeamMlp& from, const TeamMlp& to) {
  torch::NoGradGuard no_grad;
  auto src = from->parameters();
  auto dst = to->parameters();
  for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
}

void PolyakUpdate(const TeamMlp& net, const TeamMlp& target, double tau) {
  torch::NoGradGuard no_grad;
  auto src = net->parameters();
  auto dst = target->parameters();
  for (size_t i = 0; i < src.size(); ++i) dst[i].mul_(1 - tau).add_(src[i], tau);
}

void ZeroHead(const TeamMlp& net) {
  torch::NoGradGuard no_grad;
  for (auto& m : net->members()) {
    m->l3->weight.zero_();
    m->l3->bias.zero_();
  }
}

absl::Status WriteExportedActors(const TeamMlp& actor, const ActorInput& input,
                                 const std::string& path) {
  const torch::Tensor& shift = input.shift;
  const torch::Tensor& scale = input.scale;
  // Layout: for each layer l1, l2, l3: weight [E][in][out] then bias [E][out],
  // float32 little-endian; E = hunters (ensemble, loop) or 1 (shared).
  std::ofstream out(path, std::ios::binary);
  if (!out) return absl::InternalError(absl::StrCat(path, ": cannot write"));
  torch::NoGradGuard no_grad;
  auto write = [&](const torch::Tensor& t) {
    const auto c = t.contiguous().to(torch::kFloat32);
    out.write(reinterpret_cast<const char*>(c.data_ptr<float>()),
              static_cast<std::streamsize>(c.numel() * sizeof(float)));
  };
  const int64_t d = shift.size(2);
  const auto members = actor->members();
  for (int layer = 0; layer < 3; ++layer) {
    std::vector<torch::Tensor> w, bias;
    for (const auto& m : members) {
      const EnsembleLinear& lin = layer == 0 ? m->l1 : layer == 1 ? m->l2 : m->l3;
      if (layer == 0) {
        // The standardisation folded in: W' = diag(scale)·W, b' = b − shift·W'.
        const auto scaled = lin->weight * scale.reshape({1, d, 1});
        w.push_back(scaled);
        bias.push_back(lin->bias - torch::matmul(shift.reshape({1, 1, d}), scaled));
        continue;
      }
      w.push_back(lin->weight);
      bias.push_back(lin->bias);
    }
    write(torch::cat(w, 0));
    write(torch::cat(bias, 0).squeeze(1));
  }
  if (!out) return absl::InternalError(absl::StrCat(path, ": write failed"));
  return absl::OkStatus();
}

}  // namespace auvhunt::learner
