// Tests for the hunter dynamics and controllers
// (docs/model.md#vehicles-and-control).
#include "sim/vehicle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "common/angles.h"

namespace auvhunt::sim {
namespace {

constexpr double kHalfKnot = 0.5 * kKnot;
constexpr double kFifteenDeg = DegToRad(15.0);
constexpr double kTol = 1e-9;

// Extremes of one decision step, relative to the measured state at its start.
struct StepTrace {
  ControlRefs refs;
  VehicleState start, end;
  double u_min = 1e9, u_max = -1e9, w_min = 1e9, w_max = -1e9;
  double turn_min = 1e9, turn_max = -1e9;  // ψ − ψ_start, rad
  bool finite = true;
  bool heading_wrapped = true;  // ψ ∈ (−π, π] at every sub-step
  bool u_monotone = true, w_monotone = true, turn_monotone = true;
  std::vector<double> u, w, turn;  // per sub-step samples
};

// A hunter with its controller memory, stepped one decision step at a time.
class Hunter {
 public:
  explicit Hunter(const VehicleParams& params = {}) : dyn_(params) {}

  StepTrace Step(double a_u, double a_w, double a_psi, const Vec3& current = Vec3::Zero()) {
    const double action[3] = {a_u, a_w, a_psi};
    StepTrace t;
    t.start = state;
    t.refs = dyn_.BeginStep(state, action, &ctrl);
    const int n = dyn_.SubStepsPerStep();
    double prev_u = state.u, prev_w = state.w, prev_turn = 0.0;
    const double du_sign = t.refs.u_ref - state.u;
    const double dw_sign = t.refs.w_ref - state.w;
    const double dpsi_sign = t.refs.psi_ref - state.heading;
    for (int i = 0; i < n; ++i) {
      dyn_.SubStep(t.refs, current, &state, &ctrl);
      const double turn = WrapAngle(state.heading - t.start.heading);
      t.finite = t.finite && std::isfinite(state.u) && std::isfinite(state.w) &&
                 std::isfinite(state.r) && std::isfinite(state.heading) &&
                 state.position.allFinite();
      t.heading_wrapped = t.heading_wrapped && state.heading > -kPi && state.heading <= kPi;
      t.u_min = std::min(t.u_min, state.u);
      t.u_max = std::max(t.u_max, state.u);
      t.w_min = std::min(t.w_min, state.w);
      t.w_max = std::max(t.w_max, state.w);
      t.turn_min = std::min(t.turn_min, turn);
      t.turn_max = std::max(t.turn_max, turn);
      t.u_monotone = t.u_monotone && (state.u - prev_u) * du_sign >= -1e-12;
      t.w_monotone = t.w_monotone && (state.w - prev_w) * dw_sign >= -1e-12;
      t.turn_monotone = t.turn_monotone && (turn - prev_turn) * dpsi_sign >= -1e-12;
      prev_u = state.u;
      prev_w = state.w;
      prev_turn = turn;
      t.u.push_back(state.u);
      t.w.push_back(state.w);
      t.turn.push_back(turn);
    }
    t.end = state;
    return t;
  }

  const HunterDynamics& dyn() const { return dyn_; }

  VehicleState state;
  ControllerState ctrl;

 private:
  HunterDynamics dyn_;
};

VehicleParams WithSubStep(double h) {
  VehicleParams p;
  p.substep_s = h;
  return p;
}

// Time (s) at which the samples first reach `frac` of the way from `from` to
// `to`; samples are at h, 2h, ...; returns 1e9 if never.
double TimeToFraction(const std::vector<double>& x, double from, double to, double frac, double h) {
  for (size_t i = 0; i < x.size(); ++i) {
    if ((x[i] - from) / (to - from) >= frac) return h * (i + 1);
  }
  return 1e9;
}

TEST(HunterDynamicsTest, ResolvesZeroLimitsToDefaults) {
  const HunterDynamics dyn;
  EXPECT_DOUBLE_EQ(dyn.params().max_thrust_u, 30.0);
  EXPECT_DOUBLE_EQ(dyn.params().max_torque_r, 40.0);
  EXPECT_DOUBLE_EQ(dyn.params().max_thrust_w, 300.0);

  VehicleParams p;
  p.max_thrust_u = 12.0;
  p.max_torque_r = 7.0;
  p.max_thrust_w = 250.0;
  const HunterDynamics custom(p);
  EXPECT_DOUBLE_EQ(custom.params().max_thrust_u, 12.0);
  EXPECT_DOUBLE_EQ(custom.params().max_torque_r, 7.0);
  EXPECT_DOUBLE_EQ(custom.params().max_thrust_w, 250.0);
}

TEST(HunterDynamicsTest, SubStepsPerStepRounds) {
  EXPECT_EQ(HunterDynamics().SubStepsPerStep(), 20);
  EXPECT_EQ(HunterDynamics().SubStepsPerStep(2.0), 40);
  EXPECT_EQ(HunterDynamics(WithSubStep(0.1)).SubStepsPerStep(), 10);
  EXPECT_EQ(HunterDynamics(WithSubStep(0.03)).SubStepsPerStep(), 33);
}

TEST(HunterDynamicsDeathTest, RejectsBadParams) {
  VehicleParams p;
  p.substep_s = 0.2;
  EXPECT_DEATH(HunterDynamics{p}, "check failed");
  p = VehicleParams();
  p.yaw_quad_damp = -1.0;
  EXPECT_DEATH(HunterDynamics{p}, "check failed");
}

TEST(HunterDynamicsTest, BeginStepScalesAndClipsActions) {
  struct Case {
    std::string name;
    double state[3];  // measured u, w, ψ
    double a[3];      // action
    double want[3];   // u_ref, w_ref, ψ_ref
  };
  const double p10 = DegToRad(10.0);
  const Case cases[] = {
      {"full positive", {0, 0, p10}, {1, 1, 1}, {kHalfKnot, kHalfKnot, p10 + kFifteenDeg}},
      {"full negative clips u at 0", {0, 0, p10}, {-1, -1, -1}, {0, -kHalfKnot, p10 - kFifteenDeg}},
      {"outside [-1,1] is clipped",
       {1, 0.2, 0},
       {3, -7, 2},
       {1 + kHalfKnot, 0.2 - kHalfKnot, kFifteenDeg}},
      {"half action",
       {1, 0, 0},
       {0.5, -0.5, -0.5},
       {1 + 0.5 * kHalfKnot, -0.5 * kHalfKnot, -0.5 * kFifteenDeg}},
      {"clips at u_max", {4.8 * kKnot, 0, 0}, {1, 0, 0}, {5 * kKnot, 0, 0}},
      {"clips at -w_max", {0, -1.8 * kKnot, 0}, {0, -1, 0}, {0, -2 * kKnot, 0}},
      {"clips at +w_max", {0, 1.9 * kKnot, 0}, {0, 1, 0}, {0, 2 * kKnot, 0}},
      {"psi_ref is not wrapped", {0, 0, DegToRad(175)}, {0, 0, 1}, {0, 0, DegToRad(190)}},
  };
  const HunterDynamics dyn;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    VehicleState s;
    s.u = c.state[0];
    s.w = c.state[1];
    s.heading = c.state[2];
    s.r = 0.1;
    ControllerState ctrl;
    const ControlRefs refs = dyn.BeginStep(s, c.a, &ctrl);
    EXPECT_NEAR(refs.u_ref, c.want[0], 1e-12);
    EXPECT_NEAR(refs.w_ref, c.want[1], 1e-12);
    EXPECT_NEAR(refs.psi_ref, c.want[2], 1e-12);
    EXPECT_EQ(ctrl.psi_step_start, s.heading);
    EXPECT_EQ(ctrl.psi_d, s.heading);
    EXPECT_EQ(ctrl.r_d, 0.1);
    EXPECT_EQ(ctrl.u_d, s.u);
    EXPECT_EQ(ctrl.w_d, s.w);
  }
}

// Surge 0 → 5 kn in +0.5 kn steps: every step moves monotonically towards its
// reference and never past it, for several sub-step sizes.
TEST(HunterDynamicsTest, SurgeStepsDoNotOvershoot) {
  for (double h : {0.02, 0.05, 0.1}) {
    SCOPED_TRACE("substep " + std::to_string(h));
    Hunter hunter(WithSubStep(h));
    for (int k = 0; k < 12; ++k) {
      const StepTrace t = hunter.Step(1, 0, 0);
      EXPECT_TRUE(t.u_monotone) << "step " << k;
      EXPECT_LE(t.u_max, t.refs.u_ref + 1e-12) << "step " << k;
      EXPECT_LE(t.end.u - t.start.u, kHalfKnot + kTol);
      EXPECT_LE(t.u_max, hunter.dyn().params().u_max);
      if (k == 0) {
        // First step from rest: 90 % of 0.5 kn well inside the step.
        const double t90 = TimeToFraction(t.u, 0, t.refs.u_ref, 0.9, h);
        const double t98 = TimeToFraction(t.u, 0, t.refs.u_ref, 0.98, h);
        EXPECT_LE(t90, 0.6);
        EXPECT_LE(t98, 0.9);
        if (h == 0.05) {
          RecordProperty("surge_t10_s",
                         std::to_string(TimeToFraction(t.u, 0, t.refs.u_ref, 0.1, h)));
          RecordProperty("surge_t90_s", std::to_string(t90));
          RecordProperty("surge_t98_s", std::to_string(t98));
          RecordProperty("surge_step1_residual_mps", std::to_string(t.refs.u_ref - t.end.u));
        }
      }
    }
  }
}

// Holding (1, 0, 0) reaches 5 kn after ~10 decision steps.
TEST(HunterDynamicsTest, FullThrottleReachesMaxSurgeInAboutTenSteps) {
  Hunter hunter;
  const double u_max = hunter.dyn().params().u_max;
  std::vector<double> u_end;
  u_end.reserve(12);
  for (int k = 0; k < 12; ++k) u_end.push_back(hunter.Step(1, 0, 0).end.u);
  EXPECT_GE(u_end[9], 0.98 * u_max);   // after 10 s
  EXPECT_GE(u_end[10], u_max - 1e-3);  // after 11 s
  EXPECT_LE(u_end[11], u_max);
  RecordProperty("surge_after_10_steps_kn", std::to_string(u_end[9] / kKnot));
  RecordProperty("surge_after_11_steps_kn", std::to_string(u_end[10] / kKnot));
}

// Heave 0 → +2 kn → −2 kn → 0 in 0.5 kn steps: no overshoot, within limits.
TEST(HunterDynamicsTest, HeaveStepsDoNotOvershoot) {
  for (double h : {0.02, 0.05, 0.1}) {
    SCOPED_TRACE("substep " + std::to_string(h));
    Hunter hunter(WithSubStep(h));
    const double w_max = hunter.dyn().params().w_max;
    std::vector<double> actions(6, 1.0);      // up to +2 kn
    actions.insert(actions.end(), 10, -1.0);  // down to −2 kn
    actions.insert(actions.end(), 4, 1.0);    // back to 0
    for (size_t k = 0; k < actions.size(); ++k) {
      const StepTrace t = hunter.Step(0, actions[k], 0);
      EXPECT_TRUE(t.w_monotone) << "step " << k;
      if (actions[k] > 0) {
        EXPECT_LE(t.w_max, t.refs.w_ref + 1e-12) << "step " << k;
      } else {
        EXPECT_GE(t.w_min, t.refs.w_ref - 1e-12) << "step " << k;
      }
      EXPECT_LE(std::abs(t.end.w - t.start.w), kHalfKnot + kTol);
      EXPECT_LE(t.w_max, w_max);
      EXPECT_GE(t.w_min, -w_max);
      if (k == 0 && h == 0.05) {
        const double t90 = TimeToFraction(t.w, 0, t.refs.w_ref, 0.9, h);
        EXPECT_LE(t90, 0.6);
        RecordProperty("heave_t90_s", std::to_string(t90));
        RecordProperty("heave_t98_s",
                       std::to_string(TimeToFraction(t.w, 0, t.refs.w_ref, 0.98, h)));
        RecordProperty("heave_step1_residual_mps", std::to_string(t.refs.w_ref - t.end.w));
      }
    }
    // Four +0.5 kn steps bring the vehicle back from −2 kn to about 0.
    EXPECT_NEAR(hunter.state.w, 0.0, 0.02 * w_max);
  }
}

// Repeated +15° heading steps: the heading never passes ψ_ref, never turns
// more than 15° in a step, and the sustained rate is about 15°/s.
TEST(HunterDynamicsTest, HeadingStepsDoNotOvershootAndTurnAbout15DegPerS) {
  for (double h : {0.02, 0.05, 0.1}) {
    SCOPED_TRACE("substep " + std::to_string(h));
    Hunter hunter(WithSubStep(h));
    hunter.state.heading = DegToRad(100.0);  // the turn crosses ±180°
    double turned = 0.0;
    for (int k = 0; k < 12; ++k) {
      const StepTrace t = hunter.Step(0, 0, 1);
      EXPECT_TRUE(t.turn_monotone) << "step " << k;
      EXPECT_TRUE(t.heading_wrapped);
      EXPECT_LE(t.turn_max, kFifteenDeg + kTol) << "step " << k;
      EXPECT_GE(t.turn_min, -1e-12) << "step " << k;
      const double step_turn = WrapAngle(t.end.heading - t.start.heading);
      if (k >= 2) turned += step_turn;
      if (k == 0) {
        const double t90 = TimeToFraction(t.turn, 0, kFifteenDeg, 0.9, h);
        EXPECT_LE(t90, 0.9);
        if (h == 0.05) {
          RecordProperty("heading_t10_s",
                         std::to_string(TimeToFraction(t.turn, 0, kFifteenDeg, 0.1, h)));
          RecordProperty("heading_t90_s", std::to_string(t90));
          RecordProperty("heading_step1_deg", std::to_string(RadToDeg(step_turn)));
        }
      }
    }
    const double rate_deg_s = RadToDeg(turned) / 10.0;
    EXPECT_GE(rate_deg_s, 14.0);
    EXPECT_LE(rate_deg_s, 15.0);
    if (h == 0.05) {
      RecordProperty("heading_sustained_rate_deg_s", std::to_string(rate_deg_s));
    }
  }
}

// Turning right at full rate, then left: the reversal stays within 15° of
// each step's start heading.
TEST(HunterDynamicsTest, HeadingReversalKeepsStepBound) {
  Hunter hunter;
  for (int k = 0; k < 5; ++k) hunter.Step(0, 0, 1);
  for (int k = 0; k < 5; ++k) {
    const StepTrace t = hunter.Step(0, 0, -1);
    EXPECT_GE(t.turn_min, -kFifteenDeg - kTol);
    EXPECT_LE(t.turn_max, kFifteenDeg + kTol);
    EXPECT_LE(t.turn_max, DegToRad(1.0));  // little carry-over to the right
    EXPECT_LE(t.end.heading - t.start.heading, -DegToRad(13.0));
  }
}

// With zero speed and zero action, the vehicle only drifts with the current.
TEST(HunterDynamicsTest, DriftsWithCurrentAtRest) {
  Hunter hunter;
  hunter.state.position = Vec3(10, 20, 30);
  hunter.state.heading = 0.7;
  const Vec3 c(0.3, -0.2, 0.05);
  for (int k = 0; k < 10; ++k) hunter.Step(0, 0, 0, c);
  EXPECT_TRUE(hunter.state.position.isApprox(Vec3(10, 20, 30) + 10.0 * c, 1e-12));
  EXPECT_EQ(hunter.state.u, 0.0);
  EXPECT_EQ(hunter.state.w, 0.0);
  EXPECT_EQ(hunter.state.heading, 0.7);
}

// Straight run: the path length is the integral of u along the heading.
TEST(HunterDynamicsTest, KinematicsFollowHeading) {
  Hunter hunter;
  hunter.state.heading = DegToRad(-120.0);
  for (int k = 0; k < 4; ++k) hunter.Step(1, 0, 0);
  const Vec3 d = hunter.state.position;
  EXPECT_NEAR(std::atan2(d.y(), d.x()), DegToRad(-120.0), 1e-12);
  EXPECT_NEAR(d.z(), 0.0, 1e-12);
  EXPECT_GT(d.norm(), 0.0);
}

// 1000 random decision steps (with out-of-range actions and a current):
// every limit holds at every sub-step and nothing becomes NaN.
TEST(HunterDynamicsTest, RandomActionsKeepAllLimits) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> action(-1.3, 1.3);
  Hunter hunter;
  const VehicleParams& p = hunter.dyn().params();
  hunter.state.heading = 3.0;
  int clamp_touches = 0;
  double max_du = 0, max_dw = 0, max_turn = 0;
  for (int k = 0; k < 1000; ++k) {
    const Vec3 current(0.4 * std::sin(0.01 * k), 0.3, -0.05);
    const StepTrace t = hunter.Step(action(rng), action(rng), action(rng), current);
    ASSERT_TRUE(t.finite) << "step " << k;
    ASSERT_TRUE(t.heading_wrapped) << "step " << k;
    ASSERT_GE(t.u_min, 0.0) << "step " << k;
    ASSERT_LE(t.u_max, p.u_max) << "step " << k;
    ASSERT_GE(t.w_min, -p.w_max) << "step " << k;
    ASSERT_LE(t.w_max, p.w_max) << "step " << k;
    ASSERT_LE(std::max(-t.turn_min, t.turn_max), kFifteenDeg + kTol) << "step " << k;
    const double du = std::abs(t.end.u - t.start.u);
    const double dw = std::abs(t.end.w - t.start.w);
    ASSERT_LE(du, kHalfKnot + kTol) << "step " << k;
    ASSERT_LE(dw, kHalfKnot + kTol) << "step " << k;
    max_du = std::max(max_du, du);
    max_dw = std::max(max_dw, dw);
    max_turn = std::max(max_turn, std::max(-t.turn_min, t.turn_max));
    if (std::max(-t.turn_min, t.turn_max) > kFifteenDeg - 1e-9) {
      ++clamp_touches;
    }
  }
  EXPECT_LE(clamp_touches, 10);  // the clamp is a backstop, rarely reached
  RecordProperty("random_max_du_kn", std::to_string(max_du / kKnot));
  RecordProperty("random_max_dw_kn", std::to_string(max_dw / kKnot));
  RecordProperty("random_max_turn_deg", std::to_string(RadToDeg(max_turn)));
  RecordProperty("random_clamp_touches", clamp_touches);
}

// The step clamp holds even when the vehicle is given an absurd yaw rate.
TEST(HunterDynamicsTest, HeadingClampBoundsAnyYawRate) {
  Hunter hunter;
  hunter.state.heading = DegToRad(170.0);
  const double action[3] = {0, 0, 0};
  const ControlRefs refs = hunter.dyn().BeginStep(hunter.state, action, &hunter.ctrl);
  hunter.state.r = 3.0;  // rad/s, far beyond the actuator's reach
  for (int i = 0; i < 20; ++i) {
    hunter.dyn().SubStep(refs, Vec3::Zero(), &hunter.state, &hunter.ctrl);
    const double turn = WrapAngle(hunter.state.heading - DegToRad(170.0));
    ASSERT_LE(std::abs(turn), kFifteenDeg + kTol) << "sub-step " << i;
    ASSERT_TRUE(std::isfinite(hunter.state.r));
  }
}

// After a mid-step disturbance (as from a collision response) the PID pulls
// the vehicle back onto its references within a few steps, inside limits.
TEST(HunterDynamicsTest, FeedbackRecoversFromDisturbance) {
  Hunter hunter;
  for (int k = 0; k < 4; ++k) hunter.Step(1, 1, 0);
  const double action[3] = {0, 0, 0};
  const ControlRefs refs = hunter.dyn().BeginStep(hunter.state, action, &hunter.ctrl);
  for (int i = 0; i < 5; ++i) {
    hunter.dyn().SubStep(refs, Vec3::Zero(), &hunter.state, &hunter.ctrl);
  }
  hunter.state.u -= 0.3;
  hunter.state.w += 0.2;
  hunter.state.r += 0.2;
  for (int i = 5; i < 20; ++i) {
    hunter.dyn().SubStep(refs, Vec3::Zero(), &hunter.state, &hunter.ctrl);
  }
  // Hold: each new step starts from the measured state, so the vehicle
  // settles to constant speeds and heading.
  StepTrace t;
  for (int k = 0; k < 10; ++k) {
    t = hunter.Step(0, 0, 0);
    EXPECT_TRUE(t.finite);
    EXPECT_LE(t.w_max, hunter.dyn().params().w_max);
  }
  EXPECT_NEAR(t.end.u, t.start.u, 1e-3);
  EXPECT_NEAR(t.end.w, t.start.w, 1e-3);
  EXPECT_NEAR(t.end.r, 0.0, 1e-3);
  EXPECT_LT(std::abs(hunter.ctrl.u_integral) + std::abs(hunter.ctrl.w_integral) +
                std::abs(hunter.ctrl.psi_integral),
            0.05);
}

}  // namespace
}  // namespace auvhunt::sim
