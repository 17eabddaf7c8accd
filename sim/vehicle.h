// Hunter AUV dynamics and control (docs/model.md#vehicles-and-control): the
// paper's decoupled surge, yaw and heave channels (eq. 3) with REMUS-100
// coefficients, driven by PID controllers on (u_ref, ψ_ref, w_ref), integrated
// with fixed sub-steps. Coefficients, limits and gains are documented in
// docs/vehicle.md.
#ifndef AUVHUNT_SIM_VEHICLE_H_
#define AUVHUNT_SIM_VEHICLE_H_

#include <Eigen/Core>

namespace auvhunt::sim {

using Vec3 = Eigen::Vector3d;

// Kinematic and body state η = [x, y, z, ψ, u, w, r]. u and w are
// water-relative (surge along the heading, heave along +z = down).
struct VehicleState {
  Vec3 position = Vec3::Zero();  // m
  double heading = 0.0;          // ψ, rad, from +x towards +y, wrapped to (−π, π]
  double u = 0.0;                // surge, m/s, in [0, u_max]
  double w = 0.0;                // heave, m/s, in [−w_max, w_max]
  double r = 0.0;                // yaw rate, rad/s
};

// Hydrodynamic coefficients and actuator limits (REMUS-100, Prestero 2001; docs/vehicle.md).
struct VehicleParams {
  double surge_mass = 31.4;        // m − X_u̇, kg
  double surge_lin_damp = 0.0;     // −X_u, kg/s (≥ 0)
  double surge_quad_damp = 1.62;   // −X_u|u|, kg/m (≥ 0)
  double yaw_inertia = 8.33;       // Iz − N_ṙ, kg·m²
  double yaw_lin_damp = 6.7;       // −N_r, kg·m²/s
  double yaw_quad_damp = 94.0;     // −N_r|r|, kg·m²
  double heave_mass = 66.0;        // m − Z_ẇ, kg
  double heave_lin_damp = 65.6;    // −Z_w, kg/s
  double heave_quad_damp = 131.0;  // −Z_w|w|, kg/m
  double max_thrust_u = 0.0;       // |τ_u| limit, N (0 = default, 30 N)
  double max_torque_r = 0.0;       // |τ_r| limit, N·m (0 = default, 40 N·m)
  double max_thrust_w = 0.0;       // |τ_w| limit, N (0 = default, 300 N)
  double u_max = 5.0 * 0.514444;   // surge limit, m/s
  double w_max = 2.0 * 0.514444;   // heave limit, m/s
  double substep_s = 0.05;         // fixed integration sub-step, s, ≤ 0.1
};

// References for one decision step (docs/model.md#actions), already clipped to
// limits.
struct ControlRefs {
  double u_ref = 0.0;    // m/s
  double w_ref = 0.0;    // m/s
  double psi_ref = 0.0;  // rad (not wrapped: ψ + Δψ)
};

// Controller memory carried across sub-steps and decision steps. BeginStep
// resets the reference-model state (`*_d`) to the measured state; the
// integrals carry over between steps.
struct ControllerState {
  double u_integral = 0.0;      // ∫(u_d − u) dt, m
  double w_integral = 0.0;      // ∫(w_d − w) dt, m
  double psi_integral = 0.0;    // ∫(ψ_d − ψ) dt, rad·s
  double psi_step_start = 0.0;  // heading when the current decision step began
  // Reference models (docs/vehicle.md): the smooth, overshoot-free
  // trajectories towards the step's references that the PIDs track.
  double u_d = 0.0;    // desired surge, m/s
  double w_d = 0.0;    // desired heave, m/s
  double psi_d = 0.0;  // desired heading, rad (not wrapped)
  double r_d = 0.0;    // desired yaw rate, rad/s
};

// Advances a hunter by fixed sub-steps. Stateless apart from its parameters;
// safe to share across threads. Every call is allocation-free.
//
// Per decision step the caller does: refs = BeginStep(...), then
// SubStepsPerStep() times SubStep(refs, ...). Each channel tracks a
// reference model (first order for u and w, critically damped second order
// for ψ) with model feed-forward plus PID feedback, so in the nominal model
// u, w and ψ move monotonically from their measured values towards the
// references and never overshoot them.
class HunterDynamics {
 public:
  // Aborts (AUVHUNT_CHECK) on non-finite or non-positive masses, negative
  // damping or limits, or substep_s outside (0, 0.1]. Zero actuator limits
  // are replaced by the documented defaults; params() returns the resolved
  // values.
  explicit HunterDynamics(const VehicleParams& params = {});

  const VehicleParams& params() const { return params_; }

  // Computes the step's references from the policy action in [−1, 1]³
  // (finite values outside are clipped): Δu, Δw ∈ ±0.5 kn, Δψ ∈ ±15°, from
  // the measured u, w, ψ. Also records the step's start heading in `ctrl`
  // and resets its reference models to the measured state. `action` must be
  // finite (the caller rejects NaN/Inf).
  ControlRefs BeginStep(const VehicleState& state, const double action[3],
                        ControllerState* ctrl) const;

  // One integration sub-step of length params().substep_s under `refs`,
  // with the water current `current` (m/s, world frame) added to the
  // kinematics. Keeps u, w within limits and the heading within 15° of the
  // step's start heading (clamping ψ and zeroing r if it would leave).
  void SubStep(const ControlRefs& refs, const Vec3& current, VehicleState* state,
               ControllerState* ctrl) const;

  // Number of sub-steps in one decision step of `dt` seconds:
  // round(dt / substep_s).
  int SubStepsPerStep(double dt = 1.0) const;

 private:
  // Constants of one speed channel (surge or heave), resolved at
  // construction: m v̇ = −lin_damp·v − quad_damp·v|v| + τ.
  struct SpeedChannel {
    double mass, lin_damp, quad_damp;  // kg, kg/s, kg/m
    double max_tau;                    // |τ| limit, N
    double kp, ki;                     // PI gains, N·s/m, N/m
    double max_integral;               // anti-windup bound on ∫e, m
    double v_min, v_max;               // speed limits, m/s
  };

  // Advances one speed channel by one sub-step towards `ref` and returns the
  // new speed, within [v_min, v_max]; updates the reference model `v_d` and
  // the error integral.
  double AdvanceSpeed(const SpeedChannel& ch, double ref, double v, double* v_d,
                      double* integral) const;

  VehicleParams params_;  // with actuator limits resolved
  SpeedChannel surge_, heave_;
  // Heading channel: limit, PID gains and anti-windup bound (docs/vehicle.md).
  double max_tau_r_, kp_psi_, ki_psi_, kd_psi_, max_psi_integral_;
  // Reference-model rates, clamped for the sub-step (see vehicle.cc).
  double speed_ref_rate_;     // 1/T of the surge and heave models, 1/s
  double heading_ref_omega_;  // ω of the heading model, rad/s
};

}  // namespace auvhunt::sim

#endif  // AUVHUNT_SIM_VEHICLE_H_
