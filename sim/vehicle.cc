// Hunter AUV dynamics and control. Design and numbers: docs/vehicle.md.
//
// Each channel is a 2-DOF controller in the style of Fossen's
// PIDpolePlacement: a reference model turns the step's reference into a
// smooth, overshoot-free trajectory (x_d, v_d, a_d); the actuator command is
// the model inverse along that trajectory (feed-forward of inertia and
// damping) plus PID feedback on the tracking error. The feed-forward inverts
// the same discrete plant update that SubStep integrates, so in the nominal
// model the vehicle follows its reference model exactly and the feedback
// only acts after clamps, saturation or external perturbation.
#include "sim/vehicle.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"
#include "common/check.h"

namespace auvhunt::sim {
namespace {

// Per-step action bounds (docs/model.md#actions).
constexpr double kMaxDeltaSpeed = 0.5 * kKnot;       // Δu, Δw, m/s
constexpr double kMaxDeltaHeading = DegToRad(15.0);  // Δψ, rad

// Actuator limits used when VehicleParams leaves them at 0.
constexpr double kDefaultMaxThrustU = 30.0;   // N; drag at 5 kn is 10.7 N
constexpr double kDefaultMaxTorqueR = 40.0;   // N·m; 15°/s needs 8.2 N·m
constexpr double kDefaultMaxThrustW = 300.0;  // N; drag at 2 kn is 206 N

// Reference models. The speed models are first order with time constant
// kSpeedRefTimeConstant; the heading model is critically damped (ζ = 1) with
// natural frequency kHeadingRefOmega. Both limit their acceleration so that
// the feed-forward never exceeds kRefTauShare of the actuator limit, leaving
// the rest to the feedback.
constexpr double kSpeedRefTimeConstant = 0.2;  // s
constexpr double kHeadingRefOmega = 6.0;       // rad/s
constexpr double kRefTauShare = 0.8;
// Discretisation guards: the first-order model is monotone for h/T ≤ 1 and
// the semi-implicit Euler second-order model has positive real eigenvalues
// for ω·h ≤ 0.5 (one of them 0 at the bound).
constexpr double kMaxSpeedRefRateTimesH = 0.5;
constexpr double kMaxHeadingOmegaTimesH = 0.5;

// Feedback loops by pole placement (Fossen): ω_n and ζ of the error dynamics.
constexpr double kSpeedLoopOmega = 5.0;    // rad/s
constexpr double kHeadingLoopOmega = 4.0;  // rad/s
constexpr double kHeadingLoopZeta = 1.0;
// Anti-windup: the integral term may supply at most this share of the limit.
constexpr double kIntegralTauShare = 0.2;

constexpr double kTwoPi = 2.0 * kPi;

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Wraps an angle to (−π, π]; the common case (within one turn) is branch-only.
double WrapNear(double a) {
  if (a > kPi) {
    a -= kTwoPi;
  } else if (a <= -kPi) {
    a += kTwoPi;
  }
  if (a > kPi || a <= -kPi) a = WrapAngle(a);
  return a;
}

bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }
bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

HunterDynamics::HunterDynamics(const VehicleParams& params) : params_(params) {
  VehicleParams& p = params_;
  AUVHUNT_CHECK(Positive(p.surge_mass) && Positive(p.yaw_inertia) && Positive(p.heave_mass));
  AUVHUNT_CHECK(NonNegative(p.surge_lin_damp) && NonNegative(p.surge_quad_damp) &&
                NonNegative(p.yaw_lin_damp) && NonNegative(p.yaw_quad_damp) &&
                NonNegative(p.heave_lin_damp) && NonNegative(p.heave_quad_damp));
  AUVHUNT_CHECK(NonNegative(p.max_thrust_u) && NonNegative(p.max_torque_r) &&
                NonNegative(p.max_thrust_w));
  AUVHUNT_CHECK(Positive(p.u_max) && Positive(p.w_max));
  AUVHUNT_CHECK(Positive(p.substep_s) && p.substep_s <= 0.1);
  if (p.max_thrust_u == 0.0) p.max_thrust_u = kDefaultMaxThrustU;
  if (p.max_torque_r == 0.0) p.max_torque_r = kDefaultMaxTorqueR;
  if (p.max_thrust_w == 0.0) p.max_thrust_w = kDefaultMaxThrustW;

  const double h = p.substep_s;
  speed_ref_rate_ = std::min(1.0 / kSpeedRefTimeConstant, kMaxSpeedRefRateTimesH / h);
  heading_ref_omega_ = std::min(kHeadingRefOmega, kMaxHeadingOmegaTimesH / h);

  // Speed loops: first-order error dynamics m ė + d e = τ_fb. The
  // proportional gain places the pole at −ω_n (Kp = m ω_n − d, floored at
  // 0 for heavily damped plants); Fossen's Ki = ω_n/10 · Kp adds a slow
  // integrator, giving two real poles (ζ ≥ 1.58).
  auto speed_channel = [](double m, double lin, double quad, double max_tau, double v_min,
                          double v_max) {
    SpeedChannel ch;
    ch.mass = m;
    ch.lin_damp = lin;
    ch.quad_damp = quad;
    ch.max_tau = max_tau;
    ch.kp = std::max(m * kSpeedLoopOmega - lin, 0.0);
    ch.ki = kSpeedLoopOmega / 10.0 * ch.kp;
    ch.max_integral = ch.ki > 0.0 ? kIntegralTauShare * max_tau / ch.ki : 0.0;
    ch.v_min = v_min;
    ch.v_max = v_max;
    return ch;
  };
  surge_ = speed_channel(p.surge_mass, p.surge_lin_damp, p.surge_quad_damp, p.max_thrust_u, 0.0,
                         p.u_max);
  heave_ = speed_channel(p.heave_mass, p.heave_lin_damp, p.heave_quad_damp, p.max_thrust_w,
                         -p.w_max, p.w_max);

  // Heading loop: Fossen's PIDpolePlacement for I ψ̈ + d ψ̇ = τ (k = 0).
  const double wn = kHeadingLoopOmega;
  max_tau_r_ = p.max_torque_r;
  kp_psi_ = p.yaw_inertia * wn * wn;
  kd_psi_ = std::max(2.0 * kHeadingLoopZeta * wn * p.yaw_inertia - p.yaw_lin_damp, 0.0);
  ki_psi_ = wn / 10.0 * kp_psi_;
  max_psi_integral_ = kIntegralTauShare * max_tau_r_ / ki_psi_;
}

ControlRefs HunterDynamics::BeginStep(const VehicleState& state, const double action[3],
                                      ControllerState* ctrl) const {
  const double a_u = Clamp(action[0], -1.0, 1.0);
  const double a_w = Clamp(action[1], -1.0, 1.0);
  const double a_psi = Clamp(action[2], -1.0, 1.0);
  ControlRefs refs;
  refs.u_ref = Clamp(state.u + a_u * kMaxDeltaSpeed, 0.0, params_.u_max);
  refs.w_ref = Clamp(state.w + a_w * kMaxDeltaSpeed, -params_.w_max, params_.w_max);
  refs.psi_ref = state.heading + a_psi * kMaxDeltaHeading;

  ctrl->psi_step_start = state.heading;
  ctrl->u_d = Clamp(state.u, 0.0, params_.u_max);
  ctrl->w_d = Clamp(state.w, -params_.w_max, params_.w_max);
  ctrl->psi_d = state.heading;
  ctrl->r_d = state.r;
  return refs;
}

double HunterDynamics::AdvanceSpeed(const SpeedChannel& ch, double ref, double v, double* v_d,
                                    double* integral) const {
  const double h = params_.substep_s;
  // Reference model: v̇_d = (ref − v_d)/T, limited so that the feed-forward
  // m a + c·v_d(next) stays within the budget.
  const double vd = *v_d;
  const double c_d = ch.lin_damp + ch.quad_damp * std::abs(vd);
  const double inv = 1.0 / (ch.mass + c_d * h);
  const double budget = kRefTauShare * ch.max_tau;
  const double acc =
      Clamp((ref - vd) * speed_ref_rate_, (-budget - c_d * vd) * inv, (budget - c_d * vd) * inv);
  const double vd_next = vd + h * acc;
  const double tau_ff = ch.mass * acc + c_d * vd_next;

  // PI feedback with conditional integration (anti-windup): integrate only
  // while unsaturated or when the error would reduce the saturation.
  const double e = vd - v;
  double tau = tau_ff + ch.kp * e + ch.ki * *integral;
  if (std::abs(tau) < ch.max_tau || e * tau < 0.0) {
    *integral = Clamp(*integral + h * e, -ch.max_integral, ch.max_integral);
  }
  tau = Clamp(tau, -ch.max_tau, ch.max_tau);

  // Plant, damping taken implicitly (linearised at v): stable for any h.
  const double c = ch.lin_damp + ch.quad_damp * std::abs(v);
  const double v_next = (ch.mass * v + h * tau) / (ch.mass + h * c);
  *v_d = vd_next;
  return Clamp(v_next, ch.v_min, ch.v_max);
}

void HunterDynamics::SubStep(const ControlRefs& refs, const Vec3& current, VehicleState* state,
                             ControllerState* ctrl) const {
  const VehicleParams& p = params_;
  const double h = p.substep_s;

  const double u = AdvanceSpeed(surge_, refs.u_ref, state->u, &ctrl->u_d, &ctrl->u_integral);
  const double w = AdvanceSpeed(heave_, refs.w_ref, state->w, &ctrl->w_d, &ctrl->w_integral);

  // Heading reference model: ψ̈_d = ω²(ψ_ref − ψ_d) − 2ω r_d, acceleration
  // limited like the speed models; semi-implicit Euler.
  const double wn = heading_ref_omega_;
  const double rd = ctrl->r_d;
  const double c_d = p.yaw_lin_damp + p.yaw_quad_damp * std::abs(rd);
  const double inv = 1.0 / (p.yaw_inertia + c_d * h);
  const double budget = kRefTauShare * max_tau_r_;
  const double acc = Clamp(wn * wn * (refs.psi_ref - ctrl->psi_d) - 2.0 * wn * rd,
                           (-budget - c_d * rd) * inv, (budget - c_d * rd) * inv);
  const double rd_next = rd + h * acc;
  const double tau_ff = p.yaw_inertia * acc + c_d * rd_next;

  // PID on the heading error, derivative on the rate error.
  const double e_psi = WrapNear(ctrl->psi_d - state->heading);
  double tau = tau_ff + kp_psi_ * e_psi + kd_psi_ * (rd - state->r) + ki_psi_ * ctrl->psi_integral;
  if (std::abs(tau) < max_tau_r_ || e_psi * tau < 0.0) {
    ctrl->psi_integral =
        Clamp(ctrl->psi_integral + h * e_psi, -max_psi_integral_, max_psi_integral_);
  }
  tau = Clamp(tau, -max_tau_r_, max_tau_r_);
  ctrl->r_d = rd_next;
  ctrl->psi_d += h * rd_next;

  // Yaw plant (damping implicit) and heading, semi-implicit Euler.
  const double c_r = p.yaw_lin_damp + p.yaw_quad_damp * std::abs(state->r);
  double r = (p.yaw_inertia * state->r + h * tau) / (p.yaw_inertia + h * c_r);
  double psi = state->heading + h * r;
  // Hard guarantee: |ψ − ψ_start| ≤ 15° within the decision step.
  const double turned = WrapNear(psi - ctrl->psi_step_start);
  if (turned > kMaxDeltaHeading) {
    psi = ctrl->psi_step_start + kMaxDeltaHeading;
    r = 0.0;
  } else if (turned < -kMaxDeltaHeading) {
    psi = ctrl->psi_step_start - kMaxDeltaHeading;
    r = 0.0;
  }
  psi = WrapNear(psi);

  // Kinematics with the water current, using the updated velocities.
  const double cos_psi = std::cos(psi);
  const double sin_psi = std::sin(psi);
  state->position.x() += h * (u * cos_psi + current.x());
  state->position.y() += h * (u * sin_psi + current.y());
  state->position.z() += h * (w + current.z());
  state->heading = psi;
  state->u = u;
  state->w = w;
  state->r = r;
}

int HunterDynamics::SubStepsPerStep(double dt) const {
  return static_cast<int>(std::lround(dt / params_.substep_s));
}

}  // namespace auvhunt::sim
