#include "learner/predictors.h"

#include <Eigen/Dense>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/angles.h"

namespace auvhunt::learner {
namespace {

using sim::VehicleState;
using Vec3 = sim::Vec3;

// Propagates a state `t` seconds at constant surge u, heave w and turn rate r
// through ẋ = u cos ψ, ẏ = u sin ψ, ż = w, ψ̇ = r (exact for constant rates).
VehicleState Propagate(VehicleState s, double t) {
  if (t <= 0) return s;
  const double psi = s.heading;
  if (std::abs(s.r) < 1e-6) {
    s.position += Vec3(s.u * std::cos(psi) * t, s.u * std::sin(psi) * t, s.w * t);
  } else {
    const double psi2 = psi + s.r * t;
    s.position += Vec3(s.u / s.r * (std::sin(psi2) - std::sin(psi)),
                       s.u / s.r * (std::cos(psi) - std::cos(psi2)), s.w * t);
    s.heading = WrapAngle(psi2);
  }
  return s;
}

class HoldPredictor : public StatePredictor {
 public:
  const char* name() const override { return "hold"; }
  void Reset() override { have_ = false; }
  void Receive(const Packet& p) override {
    last_ = p;
    have_ = true;
  }
  VehicleState Predict(int, const VehicleState& truth) const override {
    return have_ ? last_.state : truth;
  }

 protected:
  Packet last_;
  bool have_ = false;
};

class DeadReckoningPredictor : public HoldPredictor {
 public:
  explicit DeadReckoningPredictor(double dt) : dt_(dt) {}
  const char* name() const override { return "dead_reckoning"; }
  VehicleState Predict(int now, const VehicleState& truth) const override {
    if (!have_) return truth;
    return Propagate(last_.state, (now - last_.sent_step) * dt_);
  }

 private:
  double dt_;
};

// EKF on x = [px, py, pz, ψ, u, r, w] with the constant-rate model above;
// measurements are the packets' full states (small noise), process noise on
// the rates (accelerations the model does not know).
class KalmanPredictor : public StatePredictor {
 public:
  explicit KalmanPredictor(double dt) : dt_(dt) { Reset(); }
  const char* name() const override { return "kalman"; }
  void Reset() override {
    have_ = false;
    P_ = Matrix::Identity() * 10.0;
  }
  void Receive(const Packet& p) override {
    const Vector z = ToVector(p.state);
    if (!have_) {
      x_ = z;
      P_ = Matrix::Identity() * 0.01;
      step_ = p.sent_step;
      have_ = true;
      return;
    }
    PredictTo(p.sent_step);
    Vector innovation = z - x_;
    innovation[3] = WrapAngle(innovation[3]);
    const Matrix S = P_ + R();
    const Matrix K = P_ * S.inverse();
    x_ += K * innovation;
    x_[3] = WrapAngle(x_[3]);
    P_ = (Matrix::Identity() - K) * P_;
  }
  VehicleState Predict(int now, const VehicleState& truth) const override {
    if (!have_) return truth;
    VehicleState s = FromVector(x_);
    return Propagate(s, (now - step_) * dt_);
  }

 private:
  using Vector = Eigen::Matrix<double, 7, 1>;
  using Matrix = Eigen::Matrix<double, 7, 7>;
  static Vector ToVector(const VehicleState& s) {
    Vector v;
    v << s.position.x(), s.position.y(), s.position.z(), s.heading, s.u, s.r, s.w;
    return v;
  }
  static VehicleState FromVector(const Vector& v) {
    VehicleState s;
    s.position = Vec3(v[0], v[1], v[2]);
    s.heading = v[3];
    s.u = v[4];
    s.r = v[5];
    s.w = v[6];
    return s;
  }
  static Matrix R() {
    Matrix r = Matrix::Zero();
    r.diagonal() << 0.01, 0.01, 0.01, 1e-4, 1e-3, 1e-4, 1e-3;
    return r;
  }
  void PredictTo(int step) {
    for (; step_ < step; ++step_) {
      // Jacobian of the propagation by finite differences (7 evaluations).
      const VehicleState s = FromVector(x_);
      const Vector f = ToVector(Propagate(s, dt_));
      Matrix F;
      for (int k = 0; k < 7; ++k) {
        Vector xp = x_;
        xp[k] += 1e-5;
        Vector fp = ToVector(Propagate(FromVector(xp), dt_));
        Vector diff = fp - f;
        diff[3] = WrapAngle(diff[3]);
        F.col(k) = diff / 1e-5;
      }
      Matrix Q = Matrix::Zero();
      Q.diagonal() << 0.01, 0.01, 0.01, 1e-3, 0.05, 0.01, 0.05;
      x_ = f;
      P_ = F * P_ * F.transpose() + Q;
    }
  }
  double dt_;
  bool have_ = false;
  int step_ = 0;
  Vector x_ = Vector::Zero();
  Matrix P_;
};

class OraclePredictor : public StatePredictor {
 public:
  const char* name() const override { return "oracle"; }
  void Reset() override {}
  void Receive(const Packet&) override {}
  VehicleState Predict(int, const VehicleState& truth) const override { return truth; }
};

}  // namespace

std::vector<std::string> PredictorNames() { return {"hold", "dead_reckoning", "kalman", "oracle"}; }

absl::StatusOr<std::unique_ptr<StatePredictor>> MakePredictor(const std::string& name, double dt) {
  if (name == "hold") return std::unique_ptr<StatePredictor>(new HoldPredictor());
  if (name == "dead_reckoning")
    return std::unique_ptr<StatePredictor>(new DeadReckoningPredictor(dt));
  if (name == "kalman") return std::unique_ptr<StatePredictor>(new KalmanPredictor(dt));
  if (name == "oracle") return std::unique_ptr<StatePredictor>(new OraclePredictor());
  return absl::InvalidArgumentError(
      absl::StrCat("predictor: unknown \"", name,
                   "\" (hold, dead_reckoning, kalman, oracle; mlp and ssig are "
                   "learned group predictors, see group_predictor.h)"));
}

}  // namespace auvhunt::learner
