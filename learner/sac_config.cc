#include "learner/sac_config.h"

#include "absl/strings/str_cat.h"

namespace auvhunt::learner {

absl::Status SacConfig::Validate() const {
  if (hidden < 1 || hidden > 4096)
    return absl::InvalidArgumentError("hidden: must be in [1, 4096]");
  const std::pair<const char*, double> rates[] = {
      {"actor_lr", actor_lr}, {"critic_lr", critic_lr}, {"alpha_lr", alpha_lr}};
  for (const auto& [name, lr] : rates) {
    if (!(lr > 0 && lr < 1)) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": must be in (0, 1), got ", lr));
    }
  }
  if (!(gamma > 0 && gamma <= 1)) return absl::InvalidArgumentError("gamma: must be in (0, 1]");
  if (!(tau > 0 && tau <= 1)) return absl::InvalidArgumentError("tau: must be in (0, 1]");
  if (batch_size < 1 || batch_size > 65536) {
    return absl::InvalidArgumentError("batch_size: must be in [1, 65536]");
  }
  if (!(target_entropy > -100 && target_entropy < 100)) {
    return absl::InvalidArgumentError("target_entropy: must be in (-100, 100)");
  }
  if (!(initial_alpha > 0 && initial_alpha <= 1e6)) {
    return absl::InvalidArgumentError(
        absl::StrCat("initial_alpha: must be in (0, 1e6], got ", initial_alpha));
  }
  return absl::OkStatus();
}

const char* NetworkLayoutName(NetworkLayout layout) {
  switch (layout) {
    case NetworkLayout::kLoop:
      return "loop";
    case NetworkLayout::kEnsemble:
      return "ensemble";
    case NetworkLayout::kShared:
      return "shared";
  }
  return "unknown";
}

const char* CriticInputName(CriticInput critic) {
  switch (critic) {
    case CriticInput::kPaper:
      return "paper";
    case CriticInput::kIndependent:
      return "independent";
    case CriticInput::kCentral:
      return "central";
    case CriticInput::kJoint:
      return "joint";
    case CriticInput::kGlobal:
      return "global";
  }
  return "unknown";
}

absl::Status ParseNetworkLayout(const std::string& name, NetworkLayout* layout) {
  for (auto l : {NetworkLayout::kLoop, NetworkLayout::kEnsemble, NetworkLayout::kShared}) {
    if (name == NetworkLayoutName(l)) {
      *layout = l;
      return absl::OkStatus();
    }
  }
  return absl::InvalidArgumentError(
      absl::StrCat("networks: unknown \"", name, "\" (loop, ensemble, shared)"));
}

absl::Status ParseCriticInput(const std::string& name, CriticInput* critic) {
  for (auto c : {CriticInput::kPaper, CriticInput::kIndependent, CriticInput::kCentral,
                 CriticInput::kJoint, CriticInput::kGlobal}) {
    if (name == CriticInputName(c)) {
      *critic = c;
      return absl::OkStatus();
    }
  }
  return absl::InvalidArgumentError(
      absl::StrCat("critic: unknown \"", name, "\" (paper, independent, central, joint, global)"));
}

}  // namespace auvhunt::learner
