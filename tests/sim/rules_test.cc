// Capture rule and reward terms on crafted states (docs/model.md#rewards,
// #capture-rule-and-termination).
#include "sim/rules.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/angles.h"

namespace auvhunt::sim {
namespace {

// n hunters on a horizontal ring of `radius` around `center`, starting at
// angle `start` (deg) and `spacing` (deg) apart.
std::vector<Vec3> Ring(const Vec3& center, int n, double radius, double start_deg,
                       double spacing_deg, double dz = 0.0) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    const double a = DegToRad(start_deg + i * spacing_deg);
    out.push_back(center + Vec3(radius * std::cos(a), radius * std::sin(a), dz));
  }
  return out;
}

TEST(CaptureRuleTest, Table) {
  const Vec3 e(250, 250, 100);
  const geometry::CaptureSpec rule;  // 40 m, 120°, 10 m
  struct Case {
    const char* what;
    std::vector<Vec3> hunters;
    bool captured;
  };
  std::vector<Vec3> one_far = Ring(e, 6, 30, 0, 60);
  one_far[3] = e + Vec3(40.5, 0, 0);
  std::vector<Vec3> on_top = Ring(e, 6, 30, 0, 20);  // all on one side: gap 260°
  on_top[0] = e + Vec3(0.5, 0.2, 0);                 // < 1 m: covers every bearing
  const Case cases[] = {
      {"even ring at 30 m", Ring(e, 6, 30, 0, 60), true},
      {"even ring at 39.9 m", Ring(e, 6, 39.9, 10, 60), true},
      {"one hunter at 40.5 m", one_far, false},
      {"gap of exactly 120°", Ring(e, 6, 30, 0, 48), true},
      {"gap of 125°", Ring(e, 6, 30, 0, 47), false},
      {"half ring: gap 180°+", Ring(e, 6, 30, 0, 36), false},
      {"a hunter on top of the evader", on_top, true},
      {"evader 11 m below every hunter", Ring(e, 6, 20, 0, 60, -11), false},
      {"evader 9 m below every hunter", Ring(e, 6, 20, 0, 60, -9), true},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(IsCaptured(rule, c.hunters, e), c.captured) << c.what;
  }
  geometry::CaptureSpec no_gap;
  no_gap.gap_rule = false;
  EXPECT_TRUE(IsCaptured(no_gap, Ring(e, 6, 30, 0, 36), e));
  EXPECT_FALSE(IsCaptured(rule, {}, e));
}

TEST(CaptureRuleTest, LargestGap) {
  EXPECT_NEAR(LargestBearingGap(Ring({0, 0, 0}, 4, 10, 0, 90), {0, 0, 0}), kPi / 2, 1e-12);
  EXPECT_NEAR(LargestBearingGap(Ring({0, 0, 0}, 2, 10, 170, 20), {0, 0, 0}), 2 * kPi - DegToRad(20),
              1e-9);
}

// Base inputs: two hunters far apart and far from everything.
RewardInputs Base() {
  RewardInputs in;
  in.hunters = {{0, 0, 100}, {300, 0, 100}};
  in.evader = {150, 400, 100};
  in.prev_target_dist = {(in.hunters[0] - in.evader).norm(), (in.hunters[1] - in.evader).norm()};
  in.prev_centroid_dist = 400;
  in.nearest_obstacle = {50, 50};
  return in;
}

float Term(const std::vector<float>& terms, int hunter, const char* name) {
  for (int k = 0; k < kNumRewardTerms; ++k) {
    if (std::string(RewardTermName(k)) == name) return terms[hunter * kNumRewardTerms + k];
  }
  ADD_FAILURE() << "no term " << name;
  return 0;
}

TEST(RewardTest, SafeTermFromNearestSonarHit) {
  RewardInputs in = Base();
  std::vector<float> reward, terms;
  for (auto [d, expected] :
       {std::pair{50.0, 0.0}, {40.1, 0.0}, {40.0, -0.5}, {20.0, -0.5}, {19.9, -1.0}}) {
    in.nearest_obstacle[0] = d;
    ComputeRewards(in, &reward, &terms);
    EXPECT_FLOAT_EQ(Term(terms, 0, "safe"), expected) << d;
  }
}

TEST(RewardTest, EncircleAndHoldingTerms) {
  std::vector<float> reward, terms;
  RewardInputs in = Base();
  // Two hunters 60 m apart: each 30 m from their centroid.
  in.hunters = {{100, 100, 100}, {160, 100, 100}};
  in.prev_target_dist = {1000, 1000};
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 0, "encircle"), 1.0);
  EXPECT_FLOAT_EQ(Term(terms, 0, "holding"), 0.0);
  in.hunters = {{100, 100, 100}, {125, 100, 100}};  // 25 m apart, 12.5 m from centroid
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 0, "encircle"), 0.0);
  EXPECT_FLOAT_EQ(Term(terms, 0, "holding"), -0.5);
  in.hunters = {{100, 100, 100}, {115, 100, 100}};
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 1, "holding"), -1.0);
  // shaped: holding only below 10 m.
  in.preset = RewardPreset::kShaped;
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 1, "holding"), 0.0);
  in.hunters = {{100, 100, 100}, {109, 100, 100}};
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 1, "holding"), -1.0);
}

TEST(RewardTest, HuntingTerm) {
  std::vector<float> reward, terms;
  RewardInputs in = Base();
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 0, "hunting"), 0.0) << "nobody within 50 m";
  in.evader = {20, 0, 100};         // hunter 0 is 20 m away
  in.prev_target_dist = {25, 270};  // hunter 0 got closer, hunter 1 moved away (280 now)
  in.prev_centroid_dist = 200;      // centroid (150, 0) is 130 m away now: closer
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 0, "hunting"), 2.0);
  EXPECT_FLOAT_EQ(Term(terms, 1, "hunting"), 1.0);
  in.prev_centroid_dist = 100;  // centroid moved away too
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 1, "hunting"), -1.0);
  in.preset = RewardPreset::kShaped;  // positive per-step terms ×0.1
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 0, "hunting"), 0.2f);
  EXPECT_FLOAT_EQ(Term(terms, 1, "hunting"), -1.0);
}

TEST(RewardTest, FinishTermGoesToEveryHunter) {
  std::vector<float> reward, terms;
  RewardInputs in = Base();
  const std::pair<Outcome, float> cases[] = {{Outcome::kCapture, 100},
                                             {Outcome::kObstacleCollision, -100},
                                             {Outcome::kHunterCollision, -100},
                                             {Outcome::kOutOfBounds, -100},
                                             {Outcome::kEvaderEscape, 0},
                                             {Outcome::kTimeout, 0},
                                             {Outcome::kNone, 0}};
  for (auto [outcome, expected] : cases) {
    in.outcome = outcome;
    ComputeRewards(in, &reward, &terms);
    for (int i = 0; i < 2; ++i) EXPECT_FLOAT_EQ(Term(terms, i, "finish"), expected);
  }
}

TEST(RewardTest, TermsSumToReward) {
  std::vector<float> reward, terms;
  RewardInputs in = Base();
  in.preset = RewardPreset::kShaped;
  in.evader = {20, 0, 100};
  in.prev_target_dist = {25, 270};
  ComputeRewards(in, &reward, &terms);
  for (int i = 0; i < 2; ++i) {
    float sum = 0;
    for (int k = 0; k < kNumRewardTerms; ++k) sum += terms[i * kNumRewardTerms + k];
    EXPECT_FLOAT_EQ(reward[i], sum);
  }
  // Shaping: γΦ(s′) − Φ(s) with Φ = −d/100.
  EXPECT_NEAR(Term(terms, 0, "shaping"), 0.99 * -20.0 / 100 + 25.0 / 100, 1e-6);
}

// In `shaped`, no sequence of per-step terms can be worth more than a
// capture: the positive per-step terms are at most 0.1·(1 + 2) per step, and
// potential shaping telescopes to at most Φ_max − Φ_min over an episode.
TEST(RewardTest, ShapedPerStepTermsNeverOutweighCapture) {
  const double gamma = 0.99;
  // Largest positive per-step reward found over many crafted states.
  double best_step = 0.0;
  RewardInputs in;
  in.preset = RewardPreset::kShaped;
  in.gamma = gamma;
  for (int trial = 0; trial < 2000; ++trial) {
    const double r = 20 + (trial % 40);
    in.hunters = Ring({250, 250, 100}, 6, r, trial, 60);
    in.evader = {250.0 + (trial % 7), 250, 100};
    in.prev_target_dist.assign(6, r + 3);
    in.prev_centroid_dist = 50;
    in.nearest_obstacle.assign(6, 50);
    std::vector<float> reward, terms;
    ComputeRewards(in, &reward, &terms);
    for (int i = 0; i < 6; ++i) {
      const double per_step = reward[i] - terms[i * kNumRewardTerms + 5];  // without shaping
      best_step = std::max(best_step, per_step);
    }
  }
  EXPECT_LE(best_step, 0.3 + 1e-6);
  // Discounted sum over an unbounded episode, plus the largest shaping gain
  // (the volume's diagonal, 734.8 m, over 100).
  const double bound = best_step / (1 - gamma) + std::sqrt(500.0 * 500 * 2 + 200.0 * 200) / 100;
  EXPECT_LT(bound, 100.0);
}

}  // namespace
}  // namespace auvhunt::sim

namespace auvhunt::sim {
namespace {

// `team` (docs/model.md#rewards): the hunting −1 scaled like the positive
// terms, undiscounted shaping, Φ zeroed only at capture.
TEST(TeamRewardTest, EscapePaysNoBonusAndCaptureDoes) {
  std::vector<float> reward, terms;
  RewardInputs in;
  in.preset = RewardPreset::kTeam;
  in.gamma = 0.99;
  in.hunters = {{0, 0, 100}, {300, 0, 100}};
  in.nearest_obstacle = {100, 100};
  in.evader = {20, 0, 100};
  in.prev_target_dist = {25, 270};  // hunter 1 moved away: 280 now
  in.prev_centroid_dist = 100;      // the centroid (150, 0) is 130 m away: farther
  ComputeRewards(in, &reward, &terms);
  EXPECT_FLOAT_EQ(Term(terms, 0, "hunting"), 0.2f);
  EXPECT_FLOAT_EQ(Term(terms, 1, "hunting"), -0.1f);
  EXPECT_NEAR(Term(terms, 0, "shaping"), -20.0 / 100 + 25.0 / 100, 1e-6);  // γ_s = 1
  // An escape (and a collision) keep Φ: the last step pays the same difference.
  for (Outcome o : {Outcome::kEvaderEscape, Outcome::kOutOfBounds}) {
    in.outcome = o;
    ComputeRewards(in, &reward, &terms);
    EXPECT_NEAR(Term(terms, 1, "shaping"), -280.0 / 100 + 270.0 / 100, 1e-5) << OutcomeName(o);
  }
  // `progress` zeroes Φ there: an escape pays hunter 1 +2.7.
  in.preset = RewardPreset::kProgress;
  in.outcome = Outcome::kEvaderEscape;
  ComputeRewards(in, &reward, &terms);
  EXPECT_NEAR(Term(terms, 1, "shaping"), 2.7, 1e-5);
  // A capture zeroes Φ in `team` as well.
  in.preset = RewardPreset::kTeam;
  in.outcome = Outcome::kCapture;
  ComputeRewards(in, &reward, &terms);
  EXPECT_NEAR(Term(terms, 1, "shaping"), 2.7, 1e-5);
}

TEST(TeamRewardTest, TeamPotentialCountsTheFarthestHunterAndTheGap) {
  geometry::CaptureSpec rule;  // 40 m, gap rule 120°
  const Vec3 evader(0, 0, 100);
  // Six hunters on a 30 m ring: within the radius, no gap over 60°.
  EXPECT_DOUBLE_EQ(TeamPotential(rule, Ring(evader, 6, 30, 0, 60), evader), 0.0);
  // One of them 60 m out: 20 m beyond the radius.
  auto hunters = Ring(evader, 6, 30, 0, 60);
  hunters[0] = evader + Vec3(60, 0, 0);
  EXPECT_NEAR(TeamPotential(rule, hunters, evader), -0.2, 1e-9);
  // All on one side: a 300° gap, (300 − 120)/120 · 40 m beyond.
  std::vector<Vec3> side;
  for (int k = 0; k < 6; ++k) {
    const double a = DegToRad(12.0 * k);
    side.push_back(evader + 30 * Vec3(std::cos(a), std::sin(a), 0));
  }
  EXPECT_NEAR(TeamPotential(rule, side, evader), -40.0 * (300.0 - 120.0) / 120.0 / 100, 1e-6);
  // Without the gap rule the gap term is 0.
  rule.gap_rule = false;
  EXPECT_DOUBLE_EQ(TeamPotential(rule, side, evader), 0.0);
}

}  // namespace
}  // namespace auvhunt::sim
