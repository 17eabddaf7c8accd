// Learned group predictors (docs/model.md#the-predictor-slot) on synthetic
// group trajectories: config errors, the training gate, mlp and ssig against
// `hold`, checkpoints.
#include "learner/group_predictor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "learner/cpu_threads.h"
#include "learner/group_predictor_factory.h"
#include "learner/group_state.h"

namespace auvhunt::learner {
namespace {

constexpr int kHunters = 6, kDim = kHunters * kGroupNumbersPerHunter;
constexpr int kSteps = 30;   // per synthetic episode
constexpr int kHorizon = 2;  // steps predicted past next_state

GroupStateScale Scale() {
  GroupStateScale scale;
  scale.volume = geometry::Box{sim::Vec3(0, 0, 0), sim::Vec3(500, 500, 200)};
  return scale;
}

// One episode of six hunters, each at its own constant surge, heave and turn
// rate (1 s steps): the encoded group state at every step.
std::vector<std::vector<float>> Episode(uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution(lo, hi)(rng); };
  std::vector<sim::VehicleState> hunters(kHunters);
  std::vector<double> turn(kHunters);
  for (int j = 0; j < kHunters; ++j) {
    hunters[j].position = sim::Vec3(uniform(100, 400), uniform(100, 400), uniform(60, 140));
    hunters[j].heading = uniform(-M_PI, M_PI);
    hunters[j].u = uniform(0.8, 2.5);
    hunters[j].w = uniform(-0.3, 0.3);
    turn[j] = uniform(-0.08, 0.08);
  }
  std::vector<std::vector<float>> out;
  for (int t = 0; t < kSteps; ++t) {
    out.emplace_back(kDim);
    EncodeGroupState(hunters, Scale(), out.back().data());
    for (int j = 0; j < kHunters; ++j) {
      sim::VehicleState& h = hunters[j];
      h.position += sim::Vec3(h.u * std::cos(h.heading), h.u * std::sin(h.heading), h.w);
      h.heading = std::remainder(h.heading + turn[j], 2 * M_PI);
    }
  }
  return out;
}

// Every consecutive pair of `episodes` episodes from seed `first_seed` on.
void Feed(GroupPredictor* predictor, uint64_t first_seed, int episodes) {
  for (int e = 0; e < episodes; ++e) {
    const auto states = Episode(first_seed + e);
    for (int t = 0; t + 1 < kSteps; ++t) predictor->AddPair(states[t].data(), states[t + 1].data());
  }
}

// Rows (state, next_state) with the true group state kHorizon steps later.
struct Queries {
  int rows = 0;
  std::vector<float> state, next_state, truth;
};

Queries MakeQueries(uint64_t first_seed, int episodes) {
  Queries q;
  for (int e = 0; e < episodes; ++e) {
    const auto states = Episode(first_seed + e);
    for (int t = 0; t + 1 + kHorizon < kSteps; ++t) {
      q.state.insert(q.state.end(), states[t].begin(), states[t].end());
      q.next_state.insert(q.next_state.end(), states[t + 1].begin(), states[t + 1].end());
      const auto& truth = states[t + 1 + kHorizon];
      q.truth.insert(q.truth.end(), truth.begin(), truth.end());
      ++q.rows;
    }
  }
  return q;
}

// Mean hunter position error in metres over the rows where `use` is set (all when empty).
double MeanMetres(const std::vector<float>& predicted, const std::vector<float>& truth, int rows,
                  const std::vector<uint8_t>& use = {}) {
  double sum = 0;
  int n = 0;
  for (int r = 0; r < rows; ++r) {
    if (!use.empty() && !use[r]) continue;
    for (int j = 0; j < kHunters; ++j) {
      sum += (DecodeHunter(predicted.data() + r * kDim, j, Scale()).position -
              DecodeHunter(truth.data() + r * kDim, j, Scale()).position)
                 .norm();
      ++n;
    }
  }
  return n == 0 ? 0.0 : sum / n;
}

struct Prediction {
  std::vector<float> out;
  std::vector<uint8_t> accepted;
  int num_accepted() const {
    return static_cast<int>(std::count(accepted.begin(), accepted.end(), 1));
  }
};

Prediction PredictAll(GroupPredictor* predictor, const Queries& q, int horizon = kHorizon) {
  Prediction p;
  p.out.resize(q.rows * kDim);
  p.accepted.resize(q.rows);
  predictor->Predict(q.state.data(), q.next_state.data(), q.rows, horizon, p.out.data(),
                     p.accepted.data());
  return p;
}

std::unique_ptr<GroupPredictor> Make(const GroupPredictorConfig& config) {
  auto p = MakeGroupPredictor(config);
  EXPECT_TRUE(p.ok()) << p.status();
  return std::move(p).value();
}

std::string TempDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

class GroupPredictorTest : public ::testing::Test {
 protected:
  void SetUp() override { ApplyThreadPolicy(ThreadPolicy{}); }
};

TEST_F(GroupPredictorTest, ConfigErrorsNameTheField) {
  EXPECT_TRUE(GroupPredictorConfig{}.Validate().ok());
  struct Case {
    void (*mutate)(GroupPredictorConfig*);
    const char* prefix;
  };
  const Case cases[] = {
      {[](GroupPredictorConfig* c) { c->kind = "x"; }, "kind: unknown \"x\" (ssig, mlp)"},
      {[](GroupPredictorConfig* c) { c->state_dim = 0; }, "state_dim:"},
      {[](GroupPredictorConfig* c) { c->hidden = 0; }, "hidden:"},
      {[](GroupPredictorConfig* c) { c->code_dim = 0; }, "code_dim:"},
      {[](GroupPredictorConfig* c) { c->noise_dim = -1; }, "noise_dim:"},
      {[](GroupPredictorConfig* c) { c->info_weight = -0.1; }, "info_weight:"},
      {[](GroupPredictorConfig* c) { c->lr = 0; }, "lr:"},
      {[](GroupPredictorConfig* c) { c->batch_size = 0; }, "batch_size:"},
      {[](GroupPredictorConfig* c) { c->capacity = c->batch_size - 1; }, "capacity:"},
      {[](GroupPredictorConfig* c) { c->fit_steps = -1; }, "fit_steps:"},
      {[](GroupPredictorConfig* c) { c->fit_lr = NAN; }, "fit_lr:"},
      {[](GroupPredictorConfig* c) { c->accept_epsilon = -1; }, "accept_epsilon:"},
  };
  for (const Case& c : cases) {
    GroupPredictorConfig config;
    c.mutate(&config);
    const absl::Status s = config.Validate();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << c.prefix;
    EXPECT_EQ(s.message().rfind(c.prefix, 0), 0u) << s;
    const auto created = MakeGroupPredictor(config);
    EXPECT_EQ(created.status().code(), absl::StatusCode::kInvalidArgument) << c.prefix;
  }
}

TEST_F(GroupPredictorTest, TrainingWaitsForAFullBatch) {
  for (const char* kind : {"ssig", "mlp"}) {
    GroupPredictorConfig config;
    config.kind = kind;
    config.hidden = 16;
    config.batch_size = 40;
    auto predictor = Make(config);
    const auto states = Episode(1);
    for (int t = 0; t + 1 < 40; ++t) {  // 39 pairs: one short of a batch
      predictor->AddPair(states[t % (kSteps - 1)].data(), states[t % (kSteps - 1) + 1].data());
    }
    const GroupTrainStats idle = predictor->TrainStep();
    EXPECT_EQ(idle.generator_loss, 0.0) << kind;
    EXPECT_EQ(idle.discriminator_loss, 0.0) << kind;
    EXPECT_EQ(idle.info_loss, 0.0) << kind;
    EXPECT_EQ(predictor->num_train_steps(), 0) << kind;
    EXPECT_EQ(predictor->num_pairs(), 39) << kind;
    predictor->AddPair(states[0].data(), states[1].data());
    const GroupTrainStats trained = predictor->TrainStep();
    EXPECT_EQ(predictor->num_train_steps(), 1) << kind;
    EXPECT_GT(trained.generator_loss, 0.0) << kind;
    if (std::string(kind) == "ssig") {
      EXPECT_GT(trained.discriminator_loss, 0.0);
    }
  }
}

TEST_F(GroupPredictorTest, MlpBeatsHoldTwoStepsAhead) {
  GroupPredictorConfig config;
  config.kind = "mlp";
  config.lr = 1e-3;
  auto mlp = Make(config);
  Feed(mlp.get(), 100, 40);
  for (int i = 0; i < 400; ++i) mlp->TrainStep();
  const Queries q = MakeQueries(900, 10);  // unseen episodes
  const Prediction p = PredictAll(mlp.get(), q);
  EXPECT_EQ(p.num_accepted(), q.rows);
  const double mlp_error = MeanMetres(p.out, q.truth, q.rows);
  const double hold_error = MeanMetres(q.next_state, q.truth, q.rows);
  RecordProperty("mlp_metres", std::to_string(mlp_error));
  RecordProperty("hold_metres", std::to_string(hold_error));
  std::printf("mlp %.3f m, hold %.3f m at horizon %d\n", mlp_error, hold_error, kHorizon);
  EXPECT_LT(mlp_error, 0.7 * hold_error);
}

// The ssig predictor trained on the same kind of data.
std::unique_ptr<GroupPredictor> TrainedSsig(const GroupPredictorConfig& config, int steps) {
  auto ssig = Make(config);
  Feed(ssig.get(), 100, 40);
  for (int i = 0; i < steps; ++i) ssig->TrainStep();
  return ssig;
}

// SSIG's contract. It does not beat `hold` here: a 7-number code cannot
// hold six independent hunters, and the GAN's reconstruction is far coarser
// than the few metres a hunter moves in two steps, so the errors are printed,
// not asserted.
TEST_F(GroupPredictorTest, SsigPredictionContract) {
  GroupPredictorConfig config;
  config.kind = "ssig";
  auto ssig = TrainedSsig(config, 1000);
  const Queries q = MakeQueries(900, 10);

  // Horizon 0 is next_state, accepted.
  const Prediction now = PredictAll(ssig.get(), q, 0);
  EXPECT_EQ(now.out, q.next_state);
  EXPECT_EQ(now.num_accepted(), q.rows);

  // The same networks under other acceptance thresholds (a checkpoint loaded
  // into configs that differ only in accept_epsilon).
  const std::string dir = TempDir("ssig_contract");
  ASSERT_TRUE(ssig->Save(dir).ok());
  auto predict_with = [&](double epsilon) {
    GroupPredictorConfig other = config;
    other.accept_epsilon = epsilon;
    auto loaded = Make(other);
    EXPECT_TRUE(loaded->Load(dir).ok());
    return PredictAll(loaded.get(), q);
  };
  const Prediction all = predict_with(1e30);
  EXPECT_EQ(all.num_accepted(), q.rows);
  for (float x : all.out) ASSERT_TRUE(std::isfinite(x));
  EXPECT_NE(all.out, q.next_state);
  const Prediction none = predict_with(0.0);
  EXPECT_EQ(none.num_accepted(), 0);
  EXPECT_EQ(none.out, q.next_state);

  // In between, accepted rows are the predictions and rejected rows hold
  // next_state; some threshold splits the rows.
  bool split = false;
  for (double epsilon : {0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0}) {
    const Prediction p = predict_with(epsilon);
    split = split || (p.num_accepted() > 0 && p.num_accepted() < q.rows);
    for (int r = 0; r < q.rows; ++r) {
      const auto* expected = (p.accepted[r] ? all.out : q.next_state).data() + r * kDim;
      ASSERT_TRUE(std::equal(expected, expected + kDim, p.out.data() + r * kDim))
          << "epsilon " << epsilon << " row " << r;
    }
    std::printf("ssig ε %.2f: accepted %d/%d, %.3f m on them (hold %.3f m), %.3f m overall\n",
                epsilon, p.num_accepted(), q.rows, MeanMetres(p.out, q.truth, q.rows, p.accepted),
                MeanMetres(q.next_state, q.truth, q.rows, p.accepted),
                MeanMetres(p.out, q.truth, q.rows));
  }
  EXPECT_TRUE(split);
  std::printf("ssig (every row accepted) %.3f m, hold %.3f m at horizon %d\n",
              MeanMetres(all.out, q.truth, q.rows), MeanMetres(q.next_state, q.truth, q.rows),
              kHorizon);
}

TEST_F(GroupPredictorTest, SaveLoadRoundTripAndSizeMismatch) {
  for (const char* kind : {"ssig", "mlp"}) {
    GroupPredictorConfig config;
    config.kind = kind;
    config.hidden = 32;
    config.batch_size = 50;
    config.accept_epsilon = 1e30;
    auto a = Make(config);
    Feed(a.get(), 100, 5);
    for (int i = 0; i < 20; ++i) a->TrainStep();
    const std::string dir = TempDir(std::string("group_ckpt_") + kind);
    ASSERT_TRUE(a->Save(dir).ok());

    GroupPredictorConfig reseeded = config;
    reseeded.seed = 77;
    auto b = Make(reseeded);
    const absl::Status loaded = b->Load(dir);
    ASSERT_TRUE(loaded.ok()) << loaded;
    EXPECT_EQ(b->num_pairs(), a->num_pairs()) << kind;
    EXPECT_EQ(b->num_train_steps(), 20) << kind;
    const Queries q = MakeQueries(900, 2);
    const Prediction pa = PredictAll(a.get(), q), pb = PredictAll(b.get(), q);
    EXPECT_EQ(pa.out, pb.out) << kind;
    EXPECT_EQ(pa.accepted, pb.accepted) << kind;
    // Optimiser, pairs and RNG came along: the next update is the same too.
    const GroupTrainStats sa = a->TrainStep(), sb = b->TrainStep();
    EXPECT_EQ(sa.generator_loss, sb.generator_loss) << kind;
    EXPECT_EQ(sa.discriminator_loss, sb.discriminator_loss) << kind;

    GroupPredictorConfig wider = config;
    wider.hidden = 48;
    auto c = Make(wider);
    const absl::Status mismatch = c->Load(dir);
    EXPECT_EQ(mismatch.code(), absl::StatusCode::kInvalidArgument) << kind;
    EXPECT_NE(mismatch.message().find("hidden"), std::string::npos) << mismatch;
    EXPECT_FALSE(c->Load(TempDir("group_ckpt_empty")).ok()) << kind;
  }
}

}  // namespace
}  // namespace auvhunt::learner
