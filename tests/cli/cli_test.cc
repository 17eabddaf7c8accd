// The `auvhunt` command line as a user runs it: exit codes and messages for
// good and bad input, never a crash; `layout` against a real world server.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "nlohmann/json.hpp"
#include "octomap/OcTree.h"
#include "tests/cli/cli_runner.h"
#include "tests/server/server_process.h"

namespace auvhunt {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(CliTest, ValidateAcceptsTheShippedScenarios) {
  for (const char* s : {"training", "test-a", "test-b", "test-a-current"}) {
    const Result r = RunCli(std::string("validate ") + s);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("OK"), std::string::npos);
  }
}

TEST(CliTest, ValidatePrintsTheReachRatioAndWarnsWhenTheHuntersCannotReach) {
  const Result training = RunCli("validate training");
  EXPECT_NE(training.output.find("reach ratio 0.343"), std::string::npos) << training.output;
  EXPECT_EQ(training.output.find("warning"), std::string::npos) << training.output;
  // Every hunter 230 m behind an evader 1 kn slower than them: valid, but unreachable.
  const std::string behind = WriteFile("behind.json", R"({
      "hunters": [[240, 20, 100], [260, 20, 100]],
      "evader": {"start": [250, 250, 100], "goal": [250, 505, 100]}})");
  const Result r = RunCli("validate '" + behind + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reach ratio 1.000"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("warning: the hunters cannot reach the evader's unchased course before "
                          "it escapes"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("OK"), std::string::npos) << r.output;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(CliTest, LayoutGenerateWritesTheSameValidFilesForASeed) {
  const std::string a = ::testing::TempDir() + "/gen-a";
  const std::string b = ::testing::TempDir() + "/gen-b";
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
  const Result first = RunCli("layout generate --seed 3000000 --count 3 --out '" + a + "'");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("reach ratio"), std::string::npos) << first.output;
  ASSERT_EQ(RunCli("layout generate --seed 3000000 --count 3 -q --out '" + b + "'").exit_code, 0);
  for (const char* name : {"gen-3000000.json", "gen-3000001.json", "gen-3000002.json"}) {
    const std::string text = ReadFile(a + "/" + name);
    ASSERT_FALSE(text.empty()) << name;
    EXPECT_EQ(text, ReadFile(b + "/" + name)) << name;
    const Result v = RunCli("validate '" + a + "/" + name + "'");
    EXPECT_EQ(v.exit_code, 0) << v.output;
    EXPECT_EQ(v.output.find("warning"), std::string::npos) << v.output;
  }
  EXPECT_EQ(
      ReadFile(a + "/gen-3000000.json"),
      ReadFile(std::string(AUVHUNT_SOURCE_DIR) + "/tests/geometry/testdata/gen-3000000.json"));
}

TEST(CliTest, LayoutGenerateRefusesWhatItCannotMakeAndWritesNothing) {
  const std::string out = ::testing::TempDir() + "/gen-refused";
  std::filesystem::remove_all(out);
  const std::pair<std::string, std::string> cases[] = {
      {"--count 0", "--count must be in [1, 10000]"},
      {"--count 10001", "--count must be in [1, 10000]"},
      {"--seed -1", "--seed must be >= 0"},
      {"--hunters 0", "--hunters: must be in [1, 64]"},
      {"--max-reach-ratio 0", "--max-reach-ratio: must be in (0, 1]"},
      {"--current gulf", "--current: unknown preset"},
      {"--max-reach-ratio 0.01 --count 2",
       "--max-reach-ratio: no layout of seed 3000000 at or below 0.01 in 10000 tries"},
  };
  for (const auto& [flags, message] : cases) {
    const Result r = RunCli("layout generate " + flags + " --out '" + out + "'");
    EXPECT_FALSE(r.signalled) << flags;
    EXPECT_NE(r.exit_code, 0) << flags;
    EXPECT_NE(r.output.find(message), std::string::npos) << flags << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << flags;
  }
}

// The hunters' earlier names (scripted, ompl) run the hunters they named,
// now scripted-v1 and ompl-v1, and the command says what each maps to; the
// help lists today's names, each with its earlier one.
TEST(CliTest, TheHuntersEarlierNamesRunTheSameHuntersAndSaySo) {
  for (const auto& [earlier, today] :
       {std::pair{"scripted", "scripted-v1"}, std::pair{"ompl", "ompl-v1"}}) {
    const std::string common = " --scenario training --episodes 2 --envs 2 --json -q";
    const Result old = RunCli(std::string("run --policy ") + earlier + common);
    const Result now = RunCli(std::string("run --policy ") + today + common);
    ASSERT_EQ(old.exit_code, 0) << old.output;
    ASSERT_EQ(now.exit_code, 0) << now.output;
    const std::string note =
        std::string("note: --policy \"") + earlier + "\" is the earlier name of " + today + " (";
    EXPECT_EQ(old.output.rfind(note, 0), 0u) << old.output;
    EXPECT_EQ(now.output.find("note:"), std::string::npos) << now.output;
    // The same episodes, line for line, after the note.
    EXPECT_EQ(old.output.substr(old.output.find('\n') + 1), now.output);
  }
  const Result help = RunCli("run --help");
  EXPECT_NE(help.output.find("scripted-v1 (the first scripted hunters"), std::string::npos)
      << help.output;
  EXPECT_NE(help.output.find("; earlier name: scripted)"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("; earlier name: ompl)"), std::string::npos) << help.output;
  // A comparison's methods are read the same way, one note per earlier name.
  const Result compare =
      RunCli("compare --methods scripted,scripted-v2 --scenarios training --episodes 1 -q --out " +
             ::testing::TempDir() + "/earlier_names_compare");
  ASSERT_EQ(compare.exit_code, 0) << compare.output;
  EXPECT_NE(compare.output.find("note: --methods \"scripted\" is the earlier name of scripted-v1"),
            std::string::npos)
      << compare.output;
}

// The commands' defaults differ where they should (train's reward is a
// learning aid, eval scores on the paper's test scenario); each help says why.
TEST(CliTest, EachHelpSaysWhyItsDefaultRewardAndScenarioAreTheirs) {
  const std::vector<std::pair<std::string, std::string>> says = {
      {"run", "default paper, the paper's terms as written"},
      {"eval", "default: the checkpoint's own"},
      {"eval", "default test-a, the paper's test scenario"},
      {"train", "default shaped (team with the presets"},
      {"demos", "default shaped, as train's default preset"},
  };
  for (const auto& [command, text] : says) {
    const Result help = RunCli(command + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    // CLI11 wraps nothing: the help text is on one line.
    EXPECT_NE(help.output.find(text), std::string::npos) << command << ": " << help.output;
  }
}

TEST(CliTest, LayoutSetsRunTrainAndEvaluateEverywhereAScenarioDoes) {
  const Result run =
      RunCli("run --scenario gen:5000000:3 --policy scripted --episodes 6 --protocol frozen -q");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("scenario gen:5000000:3"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("episodes            6"), std::string::npos) << run.output;
  for (const char* policy : {"ompl", "ompl-v2", "scripted-v2"}) {
    const Result r = RunCli(std::string("run --scenario gen:5000000:2 --policy ") + policy +
                            " --episodes 2 --protocol frozen -q");
    EXPECT_EQ(r.exit_code, 0) << policy << ": " << r.output;
    EXPECT_NE(r.output.find("policy " + std::string(policy)), std::string::npos) << r.output;
  }

  const std::string out = ::testing::TempDir() + "/gen_run";
  std::filesystem::remove_all(out);
  std::filesystem::remove_all(out + "-folder");
  const std::string tiny = " --envs 2 --warmup 50 --hidden 16 --batch-size 32 --eval-every 0 -q";
  const Result train =
      RunCli("train --scenario gen:3000000:4 --episodes 4" + tiny + " --out " + out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("training sac from scratch on gen:3000000:4"), std::string::npos)
      << train.output;
  // A six-hunter run from scratch says what such runs have reached here.
  EXPECT_NE(train.output.find("from scratch, the six-hunter task is rarely captured here"),
            std::string::npos)
      << train.output;
  const std::string folder = ::testing::TempDir() + "/gen_folder";
  std::filesystem::remove_all(folder);
  ASSERT_EQ(RunCli("layout generate --seed 3000000 --count 2 -q --out " + folder).exit_code, 0);
  const Result across =
      RunCli("train --layouts " + folder + " --episodes 2" + tiny + " --out " + out + "-folder");
  ASSERT_EQ(across.exit_code, 0) << across.output;
  EXPECT_NE(across.output.find("on " + folder), std::string::npos) << across.output;
  const Result eval = RunCli("eval --checkpoint " + out + " --scenario gen:5000000:2 --episodes 2");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("trained on gen:3000000:4), scenario gen:5000000:2"),
            std::string::npos)
      << eval.output;

  const std::pair<std::string, std::string> refused[] = {
      {"run --scenario gen:5000000:0 --episodes 1", "COUNT must be in [1, 10000], got 0"},
      {"run --scenario gen:x:2 --episodes 1", "is not gen:SEED:COUNT"},
      {"predictors --scenario gen:5000000:2", "--scenario: the predictors are compared on one"},
      {"run --scenario " + folder + " --server 127.0.0.1:1 --episodes 1",
       "--server: a folder of layouts"},
      {"train --scenario gen:5000000:10001 --episodes 1 --out " + out + "-bad",
       "COUNT must be in [1, 10000]"},
      {"train --layouts /no/such/folder --episodes 1 --out " + out + "-bad",
       "--layouts: \"/no/such/folder\" is not a readable folder"},
      {"train --layouts " + ::testing::TempDir() + "/gen_run --episodes 1 --out " + out + "-bad",
       "--layouts: scenario: folder"},
      {"train --layouts " + folder + " --scenario training --episodes 1 --out " + out + "-bad",
       "excludes"},
  };
  for (const auto& [args, message] : refused) {
    const Result r = RunCli(args);
    EXPECT_FALSE(r.signalled) << args;
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << ": " << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "-bad"));
}

TEST(CliTest, ValidateNeverCrashesOnBadFiles) {
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage.push_back(static_cast<char>((i * 7919) % 256));
  const std::string fifo = ::testing::TempDir() + "/layout.fifo";
  std::system(("rm -f " + fifo + " && mkfifo " + fifo).c_str());
  const std::pair<std::string, std::string> cases[] = {
      {WriteFile("empty.json", ""), "invalid JSON"},
      {WriteFile("garbage.json", garbage), "invalid JSON"},
      {WriteFile("array.json", "[]"), "must be a JSON object"},
      {WriteFile("deep.json", std::string(5000, '[') + std::string(5000, ']')), "invalid"},
      {WriteFile("bad_rect.json",
                 R"({"hunters": [[1,1,1]], "evader": {"start": [5,5,5], "goal": [5,600,5]},
                     "obstacles": [{"rect": [100, 100, 0, 0.5]}]})"),
       "obstacles[0].rect[2]: diagonal must be > 0"},
      {::testing::TempDir() + "/does_not_exist.json", "cannot open"},
      {::testing::TempDir(), "is a directory"},
      {"/dev/zero", "is not a regular file"},
      {fifo, "is not a regular file (a FIFO"},
      {WriteFile("far.json", R"({"volume": {"min": [0, 0, 0], "max": [1e308, 500, 200]},
                                 "hunters": [[1,1,1]], "evader": {"start": [5,5,5], "goal": [5,6,5]}})"),
       "volume.max[0]: must be within"},
  };
  for (const auto& [path, message] : cases) {
    const Result r = RunCli("validate '" + path + "'");
    EXPECT_FALSE(r.signalled) << path;
    EXPECT_EQ(r.exit_code, 1) << path << ": " << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << path << ": " << r.output;
  }
  // A box too large to mesh builds without an octree, and says so.
  const Result slab =
      RunCli("validate '" +
             WriteFile("slab.json", R"({"volume": {"min": [0, 0, 0], "max": [5000, 5000, 200]},
      "hunters": [[10, 10, 50]], "evader": {"start": [20, 20, 50], "goal": [30, 30, 50]},
      "obstacles": [{"box": {"min": [100, 100, 0], "max": [4900, 4900, 200]}}]})") +
             "'");
  EXPECT_EQ(slab.exit_code, 0) << slab.output;
  EXPECT_NE(slab.output.find("octree: none"), std::string::npos) << slab.output;
  EXPECT_NE(slab.output.find("over the limit of 4000000"), std::string::npos) << slab.output;
}

TEST(CliTest, EveryCommandHasHelp) {
  for (const char* cmd : {"",
                          "validate",
                          "scenarios",
                          "run",
                          "plot",
                          "view",
                          "train",
                          "eval",
                          "compare",
                          "demos",
                          "predictors",
                          "layout",
                          "layout validate",
                          "layout show",
                          "layout generate",
                          "layout from-octomap",
                          "jobs",
                          "jobs start",
                          "jobs watch",
                          "jobs list",
                          "jobs get",
                          "jobs stop",
                          "jobs resume",
                          "jobs eval",
                          "jobs export",
                          "jobs delete",
                          "jobs upload-curriculum",
                          "jobs upload-demos"}) {
    const Result r = RunCli(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << cmd;
  }
}

TEST(CliTest, JobsStartSaysWhichTrainFlagsItPassesOn) {
  const Result r = RunCli("jobs start --help");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto passed = r.output.find("Passed on to `auvhunt train`");
  const auto refused = r.output.find("Refused");
  ASSERT_NE(passed, std::string::npos) << r.output;
  ASSERT_NE(refused, std::string::npos) << r.output;
  for (const char* flag : {" --algo", " --critic-layer-norm", " --curriculum", " --env-steps"}) {
    const auto at = r.output.find(flag, passed);
    EXPECT_TRUE(at != std::string::npos && at < refused) << flag << "\n" << r.output;
  }
  for (const char* flag : {" --out", " --overwrite", " --server"}) {
    EXPECT_NE(r.output.find(flag, refused), std::string::npos) << flag << "\n" << r.output;
  }
}

TEST(CliTest, TheCommandAndBothServicesTellTheirVersion) {
  const Result cli = RunCli("--version");
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_EQ(cli.output.rfind("auvhunt 0.", 0), 0u) << cli.output;
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  const std::string bin = dir ? dir : "build/bin";
  for (const char* service : {"auvhunt-world", "auvhunt-learner"}) {
    std::string out;
    std::FILE* p = popen((bin + "/" + service + " --version 2>&1").c_str(), "r");
    ASSERT_NE(p, nullptr);
    char buf[256];
    while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
    EXPECT_EQ(pclose(p), 0) << service << ": " << out;
    EXPECT_EQ(out.rfind(std::string(service) + " 0.", 0), 0u) << out;
  }
}

// `auvhunt` links no libtorch: it hands a command over to `auvhunt-torch`
// when the command needs torch, at once for train, or when an evaluation
// reaches a learned predictor; the handed-over command prints what
// `auvhunt-torch` prints, once. Without `auvhunt-torch` beside it, a torch
// command fails by name while the others still work.
TEST(CliTest, OnlyCommandsThatNeedTorchLoadIt) {
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  const std::string bin = dir ? dir : "build/bin";
  auto output_of = [](const std::string& command) {
    std::string out;
    std::FILE* p = popen(command.c_str(), "r");
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
    const int status = pclose(p);
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, out);
  };
  for (const char* torch_free : {"auvhunt", "auvhunt-world", "auvhunt-learner"}) {
    EXPECT_EQ(output_of("ldd " + bin + "/" + torch_free).second.find("libtorch"), std::string::npos)
        << torch_free;
  }
  EXPECT_NE(output_of("ldd " + bin + "/auvhunt-torch").second.find("libtorch"), std::string::npos);
  const std::string eval = std::string(" eval --checkpoint ") + AUVHUNT_SOURCE_DIR +
                           "/results/dagger-v2-s4ac-training-s1 --scenario training --episodes 2"
                           " 2>/dev/null";
  const auto handed = output_of(bin + "/auvhunt" + eval);
  const auto direct = output_of(bin + "/auvhunt-torch" + eval);
  EXPECT_EQ(handed.first, 0) << handed.second;
  EXPECT_NE(handed.second.find("(s4ac trained on training)"), std::string::npos) << handed.second;
  EXPECT_EQ(handed.second, direct.second);
  const std::string alone =
      (std::filesystem::path(::testing::TempDir()) / "auvhunt-alone").lexically_normal().string();
  std::filesystem::remove_all(alone);
  std::filesystem::create_directories(alone);
  std::filesystem::copy_file(bin + "/auvhunt", alone + "/auvhunt");
  EXPECT_EQ(output_of(alone + "/auvhunt scenarios 2>&1").first, 0);
  const auto train = output_of(alone + "/auvhunt train --check --scenario learn-chase --out " +
                               alone + "/run 2>&1");
  EXPECT_EQ(train.first, 2) << train.second;
  EXPECT_NE(train.second.find("auvhunt train needs torch, and " + alone + "/auvhunt-torch"),
            std::string::npos)
      << train.second;
}

TEST(CliTest, TrainCheckSetsUpWithoutTraining) {
  const std::string out = ::testing::TempDir() + "/train-check";
  std::filesystem::remove_all(out);
  const Result ok = RunCli("train --check --scenario learn-chase --episodes 7 --out " + out);
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("ok: sac on learn-chase, 7 episodes"), std::string::npos) << ok.output;
  EXPECT_FALSE(std::filesystem::exists(out + "/metrics.csv"));
  const Result bad = RunCli("train --check --scenario learn-chase --critic telepathy --out " + out);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--critic"), std::string::npos) << bad.output;
}

// Every number of the learner's config is checked, out of range or not a
// number, and refused naming the flag that set it: none is replaced by a
// default in silence (max-minutes -1 or NaN no longer lifts a preset's cap).
TEST(CliTest, TrainRefusesEveryBadNumberByItsFlag) {
  const std::string out = ::testing::TempDir() + "/train-numbers";
  std::filesystem::remove_all(out);
  const std::pair<const char*, const char*> bad[] = {
      {"--hidden -1", "--hidden"},
      {"--hidden 100000", "--hidden"},
      {"--envs -3", "--envs"},
      {"--warmup -5", "--warmup"},
      {"--lr nan", "--lr"},
      {"--lr 5", "--lr"},
      {"--max-minutes -1", "--max-minutes"},
      {"--max-minutes nan", "--max-minutes"},
      {"--batch-size 100000000", "--batch-size"},
      {"--updates-per-step 1e9", "--updates-per-step"},
      {"--eval-episodes 2000000000", "--eval-episodes"},
      {"--eval-every -4", "--eval-every"},
      {"--eval-every 2000000000", "--eval-every"},
      {"--warmup 2000000000", "--warmup"},
      {"--loss 1.5", "--loss"},
      {"--extra-latency -2", "--extra-latency"},
      {"--episodes -2", "--episodes"},
      {"--initial-alpha nan", "--initial-alpha"},
      {"--seed 18446744073709551615", "--seed"},
      {"--algo maddpg --lr 5", "--lr"},
      {"--algo mappo --env-steps -5", "--env-steps"},
      {"--algo mappo --rollout-steps 0", "--rollout-steps"},
      {"--algo mappo --hidden 100000", "--hidden"},
      {"--algo mappo --clip nan", "--clip"},
  };
  for (const auto& [flags, flag] : bad) {
    const Result r =
        RunCli(std::string("train --check --scenario learn-chase ") + flags + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << flags << ": " << r.output;
    EXPECT_NE(r.output.find(std::string("auvhunt train: ") + flag + ":"), std::string::npos)
        << flags << ": " << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/metrics.csv"));
}

// Exported actors (auvhunt.actors.v3) hold the run's spec, the one the flags
// resolve to, and no flat copies of the environment's fields; a v2 folder
// still evaluates, saying what it is.
TEST(CliTest, ExportedActorsHoldTheirRunSpec) {
  const std::string flags =
      "--scenario learn-chase --episodes 2 --envs 2 --warmup 50 --hidden 16 --batch-size 32 "
      "--eval-every 0";
  const Result printed = RunCli("train --print-run-spec " + flags);
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  const std::string out = ::testing::TempDir() + "/actors-v3";
  std::filesystem::remove_all(out);
  const Result train = RunCli("train -q " + flags + " --out " + out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const nlohmann::json actors =
      nlohmann::json::parse(ReadFile(LatestCheckpoint(out) + "/actors.json"));
  EXPECT_EQ(actors.at("format"), "auvhunt.actors.v3");
  EXPECT_EQ(actors.at("run_spec"), nlohmann::json::parse(printed.output));
  for (const char* flat : {"latency", "update_period", "reward", "relative_bearing",
                           "loss_probability", "extra_latency_max", "observation", "options"}) {
    EXPECT_FALSE(actors.contains(flat)) << flat;
  }
  const Result eval = RunCli("eval --checkpoint " + out + " --scenario learn-chase --episodes 2");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  const std::string v2 =
      std::string(AUVHUNT_SCENARIO_DIR) + "/../results/maddpg-curriculum-training-s1";
  const Result old = RunCli("eval --checkpoint " + v2 + " --scenario training --episodes 1");
  EXPECT_EQ(old.exit_code, 0) << old.output;
  EXPECT_NE(old.output.find("is auvhunt.actors.v2"), std::string::npos) << old.output;
}

// A run is one runs::RunSpec: --print-run-spec prints what the flags
// resolve to, --run-spec trains such a file with only the command's own
// flags beside it, and a bad file is refused naming its dotted field.
TEST(CliTest, TrainPrintsAndTakesARunSpec) {
  const Result printed =
      RunCli("train --print-run-spec --algo maddpg --scenario learn-chase --hidden 64");
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  EXPECT_NE(printed.output.find("\"format\": \"auvhunt.run_spec.v1\""), std::string::npos)
      << printed.output;
  EXPECT_NE(printed.output.find("\"algorithm\": \"maddpg\""), std::string::npos);
  EXPECT_NE(printed.output.find("\"hidden\": 64"), std::string::npos);
  EXPECT_NE(printed.output.find("\"critic\": \"joint\""), std::string::npos)
      << "maddpg's critic is resolved: " << printed.output;
  const std::string file = WriteFile("maddpg.run_spec.json", printed.output);
  const std::string out = ::testing::TempDir() + "/run-spec-run";
  std::filesystem::remove_all(out);
  const Result check = RunCli("train --run-spec " + file + " --check --out " + out);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("ok: maddpg on learn-chase"), std::string::npos) << check.output;
  const Result again = RunCli("train --run-spec " + file + " --print-run-spec");
  EXPECT_EQ(again.output, printed.output) << "a spec prints back as it was read";
  const Result mixed = RunCli("train --run-spec " + file + " --hidden 32 --out " + out);
  EXPECT_EQ(mixed.exit_code, 2) << mixed.output;
  EXPECT_NE(mixed.output.find("--hidden: not with --run-spec"), std::string::npos) << mixed.output;
  const std::pair<const char*, const char*> bad[] = {
      {R"({"learner": {"sac": {"hidden": -1}}})", "learner.sac.hidden: "},
      {R"({"learner": {"sac": {"hiden": 64}}})", "learner.sac.hiden: unknown key"},
      {R"({"stack": {"dagger_expert": "scripted-v2", "guide": "scripted"}})",
       "stack.dagger_expert: not with stack.guide"},
      {R"({"scenario": "atlantis"})", "scenario \"atlantis\" not found"},
  };
  for (const auto& [json, message] : bad) {
    const std::string spec = WriteFile("bad.run_spec.json", json);
    const Result r = RunCli("train --run-spec " + spec + " --check --out " + out);
    EXPECT_EQ(r.exit_code, 2) << json << ": " << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << json << ": " << r.output;
  }
  const Result no_out = RunCli("train --scenario learn-chase");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_NE(no_out.output.find("--out: a run folder is required"), std::string::npos)
      << no_out.output;
  EXPECT_FALSE(std::filesystem::exists(out + "/metrics.csv"));
}

// --preset teacher records its teacher's demonstrations into the run folder
// once (a resume reuses them) and runs DAgger on scripted-v2 with the
// recipe's observation; a demo file given is used instead.
TEST(CliTest, TheTeacherPresetRecordsItsOwnDemonstrationsOnce) {
  const std::string out = ::testing::TempDir() + "/teacher-run";
  std::filesystem::remove_all(out);
  const std::string common =
      " --scenario learn-chase --pretrain-actor-steps 10 --hidden 32 --eval-every 0 -q --out " +
      out;
  const Result first = RunCli("train --preset teacher --episodes 1" + common);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find(out + "/teacher.demos: 200 episodes of scripted-v2"),
            std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("DAgger: scripted-v2 labels every observation"), std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("training sac taught by DAgger on scripted-v2 (imitation), cloning "
                              "demos its own of scripted-v2 on learn-chase"),
            std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("preset teacher, reward team"), std::string::npos) << first.output;
  EXPECT_EQ(first.output.find("rarely captured"), std::string::npos) << first.output;
  const auto recorded = std::filesystem::last_write_time(out + "/teacher.demos");
  const Result resumed = RunCli("train --preset teacher --episodes 2 --resume" + common);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(resumed.output.find("teacher.demos: 200 episodes"), std::string::npos)
      << "a resume records nothing: " << resumed.output;
  EXPECT_NE(resumed.output.find("resumed from ckpt-000001 (episode 1)"), std::string::npos);
  EXPECT_EQ(resumed.output.find("the run spec differs"), std::string::npos)
      << "a larger budget is no change of the run: " << resumed.output;
  std::ifstream state(LatestCheckpoint(out) + "/state.json");
  const std::string text((std::istreambuf_iterator<char>(state)), {});
  EXPECT_NE(text.find("\"run_spec\""), std::string::npos) << "every checkpoint holds its run spec";
  EXPECT_NE(text.find("auvhunt.run_spec.v1"), std::string::npos);
  EXPECT_EQ(std::filesystem::last_write_time(out + "/teacher.demos"), recorded);
  const Result spec =
      RunCli("train --preset teacher --print-run-spec --demos " + out + "/teacher.demos");
  ASSERT_EQ(spec.exit_code, 0) << spec.output;
  EXPECT_NE(spec.output.find("\"record_demos_with\": \"\""), std::string::npos) << spec.output;
  EXPECT_NE(spec.output.find("\"evader_velocity\": true"), std::string::npos) << spec.output;
}

// A curriculum run keeps the actors of its best window at the newest level
// in RUN/best-level (its milestones evaluate the full task, which a run below
// it never captures), and they evaluate like any exported actors.
TEST(CliTest, ACurriculumRunKeepsItsBestLevelWindow) {
  const std::string ladder = WriteFile(
      "best-level-ladder.json",
      R"({"levels": [{"hunters_required": 1, "capture_radius_m": 40, "max_gap_deg": "none",
                      "start_scale": 0.3, "evader_speed_scale": 0.5}, {}],
          "promote_at": 1.0, "window": 20})");
  const std::string out = ::testing::TempDir() + "/best-level-run";
  std::filesystem::remove_all(out);
  const Result trained = RunCli("train --algo mappo --curriculum " + ladder +
                                " --scenario training --env-steps 8192 --envs 8 --rollout-steps "
                                "64 --hidden 32 --eval-every-steps 0 -q --out " +
                                out);
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  std::ifstream state(out + "/best-level/state.json");
  const std::string text((std::istreambuf_iterator<char>(state)), {});
  EXPECT_NE(text.find("\"curriculum_level\": 0"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("\"level_window\": 20"), std::string::npos);
  EXPECT_EQ(text.find("\"level_window_successes\": 0"), std::string::npos)
      << "a window without a capture is not kept";
  const Result eval =
      RunCli("eval --checkpoint " + out + "/best-level --scenario training --episodes 2");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
}

// `run` reports success rates as eval and compare do, under the frozen
// protocol, unless --seed or --jitter choose the episodes; episodes that are
// one episode repeated say so beside their interval.
TEST(CliTest, RunIsFrozenByDefaultAndSaysWhenItsEpisodesAreOneRepeated) {
  // The best hunters by default, and compare sets them beside every classical method.
  const Result best = RunCli("run --episodes 1 -q");
  EXPECT_NE(best.output.find("policy scripted-v2,"), std::string::npos) << best.output;
  const Result methods = RunCli("compare --help");
  EXPECT_NE(methods.output.find("--methods TEXT=scripted-v1,scripted-v2,ompl-v1,ompl-v2"),
            std::string::npos)
      << methods.output;
  const Result frozen = RunCli("run --scenario training --policy scripted --episodes 4 -q");
  EXPECT_EQ(frozen.exit_code, 0) << frozen.output;
  EXPECT_NE(frozen.output.find("jitter on, seed 1000000"), std::string::npos) << frozen.output;
  EXPECT_EQ(frozen.output.find("one episode repeated"), std::string::npos) << frozen.output;
  const Result same =
      RunCli("run --scenario training --policy scripted --episodes 4 --protocol frozen -q");
  auto before_wall_time = [](const std::string& out) {
    return out.substr(0, out.find("wall time"));
  };
  EXPECT_EQ(before_wall_time(same.output), before_wall_time(frozen.output));
  const Result seeded =
      RunCli("run --scenario training --policy scripted --episodes 4 --seed 3 -q");
  EXPECT_EQ(seeded.exit_code, 0) << seeded.output;
  EXPECT_NE(seeded.output.find("jitter off, seed 3"), std::string::npos) << seeded.output;
  EXPECT_NE(seeded.output.find("the 4 episodes are one episode repeated"), std::string::npos)
      << seeded.output;
  const Result jittered =
      RunCli("run --scenario training --policy scripted --episodes 4 --protocol none --jitter -q");
  EXPECT_NE(jittered.output.find("jitter on, seed 0"), std::string::npos) << jittered.output;
  const Result both = RunCli("run --episodes 2 --protocol frozen --seed 3 -q");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.output.find("--seed: the frozen protocol sets the seeds"), std::string::npos)
      << both.output;
  const Result finetune = RunCli("run --episodes 2 --protocol finetune -q");
  EXPECT_EQ(finetune.exit_code, 2);
  EXPECT_NE(finetune.output.find("--protocol: frozen (the default) or none"), std::string::npos)
      << finetune.output;
}

TEST(CliTest, RunPrintsTheSummaryAndJson) {
  const Result table = RunCli("run --scenario training --policy scripted --episodes 3 -q");
  EXPECT_EQ(table.exit_code, 0) << table.output;
  EXPECT_NE(table.output.find("success"), std::string::npos);
  EXPECT_NE(table.output.find("95% CI"), std::string::npos);
  const Result json = RunCli("run --scenario test-b --policy random --episodes 2 --json -q");
  EXPECT_EQ(json.exit_code, 0) << json.output;
  EXPECT_NE(json.output.find("\"episode\":1"), std::string::npos) << json.output;
  EXPECT_NE(json.output.find("\"outcome\""), std::string::npos);
  const Result bad = RunCli("run --policy telepathy --episodes 1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--policy"), std::string::npos);
}

// `eval` writes one of its frozen episodes' trajectory, as `run` does, and
// refuses it under fine-tuning by the flag.
TEST(CliTest, EvalWritesAFrozenEpisodesTrajectory) {
  const std::string actors =
      std::string(AUVHUNT_SOURCE_DIR) + "/results/mappo-curriculum-dr-training-s1";
  const std::string path = ::testing::TempDir() + "/eval-trajectory.json";
  std::filesystem::remove(path);
  const Result r =
      RunCli("eval --checkpoint " + actors + " --scenario training --episodes 3 --trajectory-out " +
             path + " --trajectory-episode 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("trajectory of episode 2 written to"), std::string::npos) << r.output;
  const nlohmann::json t = nlohmann::json::parse(ReadFile(path));
  EXPECT_GT(t["frames"].size(), 2u);
  EXPECT_EQ(t["episode"], 2);
  const Result outside =
      RunCli("eval --checkpoint " + actors + " --scenario training --episodes 3 --trajectory-out " +
             path + " --trajectory-episode 3");
  EXPECT_EQ(outside.exit_code, 2);
  EXPECT_NE(outside.output.find("--trajectory-episode: 3 is not among the 3 episodes"),
            std::string::npos)
      << outside.output;
}

// `view` writes one self-contained page from trajectory files, which carry
// what it shows, and refuses what it cannot show with the file and the
// reason, writing nothing.
TEST(CliTest, ViewWritesOnePageAndRefusesWhatItCannotShow) {
  const std::string dir = ::testing::TempDir() + "/view";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string a = dir + "/a.json";
  const Result run = RunCli(
      "run --policy scripted-v2 --scenario test-b --episodes 1 -q "
      "--trajectory-out " +
      a);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json t = nlohmann::json::parse(ReadFile(a));
  ASSERT_GT(t["frames"].size(), 2u);
  const nlohmann::json& f1 = t["frames"][1];
  EXPECT_EQ(f1["sonar"].size(), 6u);
  EXPECT_EQ(f1["sonar"][0].size(), 6u);
  EXPECT_EQ(f1["sonar"][0][0].size(), 3u);
  EXPECT_EQ(f1["information_ages"].size(), 6u);
  EXPECT_EQ(f1["information_ages"][0].size(), 5u);
  EXPECT_EQ(f1["reward_terms"].size(), 6u);
  EXPECT_EQ(f1["reward_terms"][0].size(), t["reward_term_names"].size());
  EXPECT_FALSE(t["frames"][0].contains("reward_terms"));
  EXPECT_EQ(t["obstacle_boxes"].size(), t["layout"]["obstacles"].size());
  EXPECT_EQ(t["sonar_config"]["range_m"], 50.0);

  const std::string page = dir + "/page.html";
  const std::string old = std::string(AUVHUNT_SOURCE_DIR) + "/clients/plot/sample_trajectory.json";
  const Result ok = RunCli("view " + a + " " + old + " --label v2 --label sample --out " + page);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const std::string html = ReadFile(page);
  EXPECT_NE(html.find("id=\"auvhunt-data\""), std::string::npos);
  EXPECT_NE(html.find("Loading the episode viewer"), std::string::npos);
  EXPECT_NE(html.find("different layouts"), std::string::npos);  // test-b beside training
  size_t closers = 0;
  for (size_t at = html.find("</script"); at != std::string::npos;
       at = html.find("</script", at + 1))
    ++closers;
  EXPECT_EQ(closers, 2u) << "the data and the script each end their own element";
  EXPECT_EQ(html.find("src=\"http"), std::string::npos) << "the page loads nothing";

  const std::string text = ReadFile(a);
  const std::string truncated = WriteFile("view-truncated.json", text.substr(0, text.size() / 2));
  nlohmann::json empty = t;
  empty["frames"] = nlohmann::json::array();
  nlohmann::json broken = t;
  broken["frames"][3]["hunters"][2] = "here";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {truncated, "not valid JSON"},
      {WriteFile("view-foreign.json", "{\"hello\": 1}"), "not an auvhunt trajectory"},
      {WriteFile("view-empty.json", empty.dump()), "empty trajectory"},
      {WriteFile("view-blank.json", "\n"), "the file is empty"},
      {WriteFile("view-broken.json", broken.dump()), "frames[3].hunters[2]"},
      {dir + "/missing.json", "no such file"},
      {dir, "not a regular file"},
  };
  for (const auto& [file, reason] : refused) {
    const std::string out = dir + "/refused.html";
    const Result r = RunCli("view " + a + " " + file + " --out " + out);
    EXPECT_EQ(r.exit_code, 1) << file << ": " << r.output;
    EXPECT_NE(r.output.find(reason), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << file;
  }
  std::string nine;
  for (int k = 0; k < 9; ++k) nine += a + " ";
  const Result many = RunCli("view " + nine + "--out " + dir + "/many.html");
  EXPECT_EQ(many.exit_code, 1);
  EXPECT_NE(many.output.find("at most 8"), std::string::npos) << many.output;
  const Result labels = RunCli("view " + a + " " + a + " --label one --out " + dir + "/l.html");
  EXPECT_EQ(labels.exit_code, 2);
  EXPECT_NE(labels.output.find("--label"), std::string::npos) << labels.output;
  const Result nowhere = RunCli("view " + a + " --out /proc/auvhunt-no/page.html");
  EXPECT_EQ(nowhere.exit_code, 1);
  EXPECT_NE(nowhere.output.find("--out"), std::string::npos) << nowhere.output;
}

// 4096 slabs over a 10 km volume's whole footprint: `validate` builds the
// world within the box grid's budget and says what it holds.
TEST(CliTest, ValidateBuildsAFullVolumeLayoutWithinItsCountedBudget) {
  std::string json = R"({"volume": {"min": [0, 0, 0], "max": [10000, 10000, 400]},
    "hunters": [[50, 55, 365], [150, 100, 300]],
    "evader": {"start": [350, 55, 265], "goal": [9000, 9000, 375]}, "obstacles": [)";
  for (int i = 0; i < 4096; ++i) {
    json += std::string(i ? "," : "") + "{\"box\": {\"min\": [0, 0, " + std::to_string(0.05 * i) +
            "], \"max\": [10000, 10000, " + std::to_string(0.05 * i + 0.01) + "]}}";
  }
  const Result r = RunCli("validate '" + WriteFile("slabs.json", json + "]}") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto at = r.output.find("geometry: ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const double mb = std::atof(r.output.c_str() + at + 10);
  EXPECT_GT(mb, 0.8) << r.output;   // a few hundred bytes a box at least
  EXPECT_LT(mb, 80.0) << r.output;  // the grid's 64 MiB and the boxes
  EXPECT_NE(r.output.find("box grid: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("octree: none"), std::string::npos) << r.output;
}

// A dense field of boxes makes a large layout; the exact and the bullet
// back-ends run it to the same episodes, and `auto` picks bullet there.
TEST(CliTest, LargeLayoutsRunTheSameOnEveryBackEnd) {
  const std::string dir = ::testing::TempDir() + "/field";
  std::filesystem::remove_all(dir);
  const Result made = RunCli("layout generate --seed 7000000 --field 600 -q --out " + dir);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const std::string layout = dir + "/gen-7000000.json";
  EXPECT_EQ(nlohmann::json::parse(ReadFile(layout))["obstacles"].size(), 606u);
  const Result validate = RunCli("validate " + layout);
  EXPECT_EQ(validate.exit_code, 0) << validate.output;
  EXPECT_NE(validate.output.find("sonar backend: bullet"), std::string::npos) << validate.output;
  std::string episodes[3];
  const char* backends[3] = {"exact", "bullet", "auto"};
  for (int b = 0; b < 3; ++b) {
    const Result r = RunCli(
        "run --policy scripted-v2 --episodes 6 --envs 3 --protocol frozen -q "
        "--json --backend " +
        std::string(backends[b]) + " --scenario " + layout);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    episodes[b] = r.output;
  }
  EXPECT_NE(episodes[0].find("\"episode\":5"), std::string::npos);
  EXPECT_EQ(episodes[0], episodes[1]);
  EXPECT_EQ(episodes[0], episodes[2]);
  const Result bad = RunCli("run --backend telepathy --episodes 1");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--backend: unknown \"telepathy\""), std::string::npos) << bad.output;
  const Result too_many = RunCli("layout generate --seed 1 --field 4095 -q --out " + dir + "/x");
  EXPECT_EQ(too_many.exit_code, 2) << too_many.output;
  EXPECT_NE(too_many.output.find("--field: must be in [0, 4090]"), std::string::npos)
      << too_many.output;
  const Result thin =
      RunCli("layout generate --seed 1 --field 10 --field-width 0 -q --out " + dir + "/x");
  EXPECT_EQ(thin.exit_code, 2) << thin.output;
  EXPECT_NE(thin.output.find("--field-width: must be > 0"), std::string::npos) << thin.output;
}

// A .bt map becomes a layout's boxes, which the hunters then run in; a map
// that covers a start is refused naming it, and nothing is written.
TEST(CliTest, AnOctomapBecomesALayoutOfBoxes) {
  const std::string dir = ::testing::TempDir() + "/octomap_layout";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto write_map = [&](const std::string& name, double x0, double x1) {
    octomap::OcTree tree(1.0);
    for (double x = x0 + 0.5; x < x1; x += 1.0)
      for (double y = 180.5; y < 220; y += 1.0)
        for (double z = 0.5; z < 200; z += 1.0) tree.updateNode(octomap::point3d(x, y, z), true);
    tree.updateInnerOccupancy();
    EXPECT_TRUE(tree.writeBinary(dir + "/" + name));
  };
  write_map("block.bt", 240, 250);  // clear of test-a's starts
  const Result made =
      RunCli("layout from-octomap " + dir + "/block.bt --base test-a --out " + dir + "/block.json");
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const auto layout = nlohmann::json::parse(ReadFile(dir + "/block.json"));
  EXPECT_FALSE(layout.contains("octomap"));
  EXPECT_GE(layout["obstacles"].size(), 1u);
  EXPECT_LE(layout["obstacles"].size(), 400u);  // 10 × 40 columns at most
  const Result run =
      RunCli("run --policy scripted-v2 --episodes 2 -q --scenario " + dir + "/block.json");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  {  // a 20 m cube round test-a's first hunter start, (50, 55, 65)
    octomap::OcTree tree(1.0);
    for (double x = 40.5; x < 60; x += 1.0)
      for (double y = 45.5; y < 65; y += 1.0)
        for (double z = 55.5; z < 75; z += 1.0) tree.updateNode(octomap::point3d(x, y, z), true);
    tree.updateInnerOccupancy();
    ASSERT_TRUE(tree.writeBinary(dir + "/start.bt"));
  }
  const Result bad =
      RunCli("layout from-octomap " + dir + "/start.bt --base test-a --out " + dir + "/start.json");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("hunters[0]: start"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/start.json"));
  const Result missing =
      RunCli("layout from-octomap " + dir + "/none.bt --out " + dir + "/none.json");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("MAP: "), std::string::npos) << missing.output;
}

// --backend reaches train, eval and world servers: on test-a-moving (two
// moving obstacles) a run trained with the bullet back-end is evaluated to
// the same episodes on exact and bullet, in-process and on a server; a bad
// name is refused naming the flag.
TEST(CliTest, TrainEvalAndServersTakeTheBackEnd) {
  const std::string out = ::testing::TempDir() + "/backend_run";
  std::filesystem::remove_all(out);
  const std::string tiny = " --envs 2 --warmup 50 --hidden 16 --batch-size 32 --eval-every 0 -q";
  const Result train = RunCli("train --scenario test-a-moving --backend bullet --episodes 2" +
                              tiny + " --out " + out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  testing::ServerProcess server;
  ASSERT_GT(server.port(), 0);
  const std::string address = " --server 127.0.0.1:" + std::to_string(server.port());
  std::string outputs[4];
  const std::string where[4] = {" --backend exact", " --backend bullet",
                                address + " --backend exact", address + " --backend bullet"};
  for (int k = 0; k < 4; ++k) {
    const Result eval = RunCli("eval --checkpoint " + out +
                               " --scenario test-a-moving --episodes 4 --envs 2" + where[k]);
    ASSERT_EQ(eval.exit_code, 0) << where[k] << ": " << eval.output;
    // The table without its wall-time line.
    outputs[k] = eval.output.substr(0, eval.output.find("wall time"));
  }
  EXPECT_NE(outputs[0].find("episodes            4"), std::string::npos) << outputs[0];
  for (int k = 1; k < 4; ++k) EXPECT_EQ(outputs[k], outputs[0]) << where[k];
  const Result bad_train = RunCli("train --backend telepathy --episodes 1 --out " + out + "-bad");
  EXPECT_EQ(bad_train.exit_code, 2) << bad_train.output;
  EXPECT_NE(bad_train.output.find("--backend: unknown \"telepathy\""), std::string::npos)
      << bad_train.output;
  // With a server the name is checked before anything is sent (the server's
  // own check, naming config.backend, is the world service's test).
  const Result bad_remote = RunCli("run --episodes 1 --backend telepathy" + address);
  EXPECT_EQ(bad_remote.exit_code, 2) << bad_remote.output;
  EXPECT_NE(bad_remote.output.find("--backend: unknown \"telepathy\""), std::string::npos)
      << bad_remote.output;
}

// A lossy channel is one flag away, trains with a per-link predictor, is
// remembered by the checkpoint, and a bad value names the field.
TEST(CliTest, LossyChannelTrainsEvaluatesAndRejectsBadValues) {
  const std::string out = ::testing::TempDir() + "/lossy_run";
  std::system(("rm -rf " + out).c_str());
  const Result train = RunCli(
      "train --scenario learn-chase --episodes 2 --envs 2 --warmup 50 --hidden 16 --batch-size 32 "
      "--eval-every 0 -q --loss 0.5 --extra-latency 2 --predictor kalman --out " +
      out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("loss 0.5, extra latency 0..2"), std::string::npos) << train.output;
  std::ifstream actors(LatestCheckpoint(out) + "/actors.json");
  const std::string info((std::istreambuf_iterator<char>(actors)), {});
  EXPECT_NE(info.find("\"loss_probability\": 0.5"), std::string::npos) << info;
  const Result eval = RunCli("eval --checkpoint " + out + " --scenario learn-chase --episodes 2");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  const Result run = RunCli("run --scenario training --policy scripted --episodes 1 --loss 0.3 -q");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("loss 0.3"), std::string::npos) << run.output;
  const Result bad = RunCli("run --scenario training --episodes 1 --loss 1.5 -q");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("loss_probability"), std::string::npos) << bad.output;
  const Result ssig = RunCli(
      "train --algo s4ac --scenario learn-chase --episodes 1 --loss 0.2 "
      "--eval-every 0 -q --out " +
      out + "-ssig");
  EXPECT_EQ(ssig.exit_code, 2);
  EXPECT_NE(ssig.output.find("lossless"), std::string::npos) << ssig.output;
}

// S4AC end to end: a tiny training run writes SSIG into its checkpoint, and
// eval and run --policy learned predict through the saved SSIG.
TEST(CliTest, S4acTrainsAndEvaluatesThroughItsSavedPredictor) {
  const std::string out = ::testing::TempDir() + "/s4ac_run";
  std::system(("rm -rf " + out).c_str());
  const Result train = RunCli(
      "train --algo s4ac --scenario learn-chase --episodes 2 --envs 2 --warmup 50 --hidden 16 "
      "--batch-size 32 --eval-every 0 -q --out " +
      out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("predictor ssig"), std::string::npos) << train.output;
  EXPECT_TRUE(std::ifstream(LatestCheckpoint(out) + "/ssig_generator.pt").good());
  const Result eval = RunCli("eval --checkpoint " + out + " --scenario learn-chase --episodes 3");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("success"), std::string::npos) << eval.output;
  const Result run = RunCli("run --policy learned --checkpoint " + out +
                            " --scenario learn-chase --episodes 2 -q");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const Result wrong =
      RunCli("train --algo s4ac --predictor kalman --scenario learn-chase --out " + out + "-bad");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.output.find("--predictor"), std::string::npos) << wrong.output;
}

// Trained actors bring their episode configuration: no observation or
// channel flags are needed, a flag given overrides and is reported, and a
// layout the actors cannot drive is refused by name.
TEST(CliTest, LearnedActorsBringTheirEpisodeConfiguration) {
  const std::string ckpt = std::string(AUVHUNT_SCENARIO_DIR) + "/../results/sac-training";
  const Result run = RunCli("run --policy learned --checkpoint " + ckpt +
                            " --scenario training --episodes 2 --envs 2");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("auvhunt.actors.v1"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("reward progress, delay L=2"), std::string::npos) << run.output;
  const Result eval =
      RunCli("eval --checkpoint " + ckpt + " --scenario test-b --episodes 2 --envs 2");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  EXPECT_NE(eval.output.find("success"), std::string::npos) << eval.output;
  const Result overridden = RunCli("run --policy learned --checkpoint " + ckpt +
                                   " --scenario training --episodes 1 --delay 4 -q");
  EXPECT_EQ(overridden.exit_code, 0) << overridden.output;
  EXPECT_NE(overridden.output.find("--delay 4 (the checkpoint has 2)"), std::string::npos)
      << overridden.output;
  EXPECT_NE(overridden.output.find("delay L=4"), std::string::npos) << overridden.output;
  const Result wrong = RunCli("run --policy learned --checkpoint " + ckpt +
                              " --scenario learn-chase --episodes 1 -q");
  EXPECT_EQ(wrong.exit_code, 2) << wrong.output;
  EXPECT_NE(wrong.output.find("cannot drive learn-chase: num_hunters"), std::string::npos)
      << wrong.output;
}

// Jump-start: the scripted hunters guide the first steps of each training
// episode; a handover outside the episode is refused by flag, nothing written.
TEST(CliTest, TrainsWithAGuideAndRefusesAHandoverOutsideTheEpisode) {
  const std::string out = ::testing::TempDir() + "/guided_run";
  std::system(("rm -rf " + out + " " + out + "-bad").c_str());
  const Result train = RunCli(
      "train --scenario learn-chase --episodes 2 --envs 2 --warmup 50 --hidden 16 --batch-size 32 "
      "--eval-every 0 -q --guide scripted --guide-steps 40 --out " +
      out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("guide handover      step 40"), std::string::npos) << train.output;
  std::ifstream state(LatestCheckpoint(out) + "/state.json");
  const std::string text((std::istreambuf_iterator<char>(state)), {});
  // The guide given by its earlier name is recorded by today's, and the run
  // says so.
  EXPECT_NE(text.find("\"guide\": \"scripted-v1\""), std::string::npos) << text;
  EXPECT_NE(train.output.find("note: --guide \"scripted\" is the earlier name of scripted-v1"),
            std::string::npos)
      << train.output;
  const Result bad = RunCli(
      "train --scenario learn-chase --guide scripted --guide-steps 151 --out " + out + "-bad");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--guide-steps: must be in [0, 150]"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::ifstream(out + "-bad/latest").good());
  const Result unknown =
      RunCli("train --scenario learn-chase --guide oracle --out " + out + "-bad");
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("--guide: unknown"), std::string::npos) << unknown.output;
}

// MADDPG through the CLI: trained, evaluated frozen and fine-tuned from its
// folder, its options recorded; MADDPG's flags refused out of range or for
// another learner.
TEST(CliTest, TrainsMaddpgAndEvaluatesAndFinetunesIt) {
  const std::string out = ::testing::TempDir() + "/maddpg_run";
  std::system(("rm -rf " + out + " " + out + "-bad").c_str());
  const std::string common =
      " --scenario learn-chase --episodes 2 --envs 2 --warmup 50 --hidden 16 --batch-size 32 "
      "--eval-every 0 -q ";
  const Result train = RunCli("train --algo maddpg --noise 0.2" + common + "--out " + out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const std::string text = ReadFile(LatestCheckpoint(out) + "/state.json");
  EXPECT_NE(text.find("\"learner\": \"maddpg\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"critic\": \"joint\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"noise_start\": 0.2"), std::string::npos) << text;
  const Result frozen =
      RunCli("eval --checkpoint " + out + " --scenario learn-chase --episodes 2 --envs 2");
  ASSERT_EQ(frozen.exit_code, 0) << frozen.output;
  const Result finetune =
      RunCli("eval --checkpoint " + out +
             " --scenario learn-chase --episodes 2 --envs 2 --protocol finetune");
  ASSERT_EQ(finetune.exit_code, 0) << finetune.output;
  EXPECT_NE(finetune.output.find("episodes            2"), std::string::npos) << finetune.output;

  struct Bad {
    std::string args, message;
  } bad[] = {
      {"--algo maddpg --noise 1.5", "--noise: σ must be in [0, 1]"},
      {"--algo maddpg --noise -0.2", "--noise: σ must be in [0, 1]"},
      {"--algo maddpg --noise-end nan", "--noise-end: σ must be in [0, 1]"},
      {"--algo maddpg --noise-decay -5", "--noise-decay: must be >= 0"},
      {"--algo maddpg --dagger-loss likelihood", "--dagger-loss: maddpg's deterministic actors"},
      {"--algo maddpg --target-entropy -1.5", "--target-entropy: SAC's entropy setting"},
      {"--algo maddpg --no-entropy-backup", "--no-entropy-backup: SAC's entropy setting"},
      {"--algo maddpg --initial-alpha 0.5", "--initial-alpha: SAC's entropy setting"},
      {"--algo sac --noise-end 0.1", "--noise-end: MADDPG's exploration noise (--algo maddpg)"},
      {"--algo sac --noise 0.2", "--noise: MADDPG's exploration noise (--algo maddpg)"},
      {"--algo maddpg --critic everything", "--critic: unknown \"everything\""},
      {"--algo ppo", "--algo: unknown \"ppo\" (sac, sac-oracle, s4ac, maddpg, mappo)"},
  };
  for (const auto& b : bad) {
    const Result r = RunCli("train " + b.args + common + "--out " + out + "-bad");
    EXPECT_EQ(r.exit_code, 2) << b.args << "\n" << r.output;
    EXPECT_NE(r.output.find(b.message), std::string::npos) << b.args << "\n" << r.output;
    EXPECT_FALSE(std::ifstream(out + "-bad/latest").good()) << b.args;
  }
}

// DAgger: the scripted hunters label the learner's episodes; the run names
// its expert, and fine-tuning it keeps that expert; an unknown expert or one
// with a guide is refused by flag.
TEST(CliTest, TrainsWithDaggerAndRefusesWhatItCannotBe) {
  const std::string out = ::testing::TempDir() + "/dagger_run";
  std::system(("rm -rf " + out + " " + out + "-bad").c_str());
  const Result train = RunCli(
      "train --scenario learn-chase --episodes 2 --envs 2 --hidden 16 --batch-size 32 "
      "--eval-every 0 -q --dagger scripted-fit --ring-progress --out " +
      out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("DAgger: scripted-fit labels"), std::string::npos) << train.output;
  std::ifstream state(LatestCheckpoint(out) + "/state.json");
  const std::string text((std::istreambuf_iterator<char>(state)), {});
  EXPECT_NE(text.find("\"dagger\": \"scripted-fit\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"ring_progress\": true"), std::string::npos) << text;
  // Fine-tuning keeps the rule: the expert, built again by name, labels the test episodes.
  const Result finetune =
      RunCli("eval --checkpoint " + out +
             " --scenario learn-chase --episodes 2 --envs 2 --protocol finetune");
  ASSERT_EQ(finetune.exit_code, 0) << finetune.output;
  EXPECT_NE(finetune.output.find("finetune: scripted-fit labels the test episodes"),
            std::string::npos)
      << finetune.output;
  EXPECT_NE(finetune.output.find("episodes            2"), std::string::npos) << finetune.output;
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"--dagger oracle", "--dagger: unknown \"oracle\""},
           {"--dagger scripted --dagger-loss l1", "--dagger-loss: unknown \"l1\""},
           {"--dagger scripted --dagger-learner ppo", "--dagger-learner: unknown \"ppo\""},
           {"--dagger scripted --dagger-learner sac", "--bc-weight: --dagger-learner sac needs"},
           {"--dagger scripted --guide scripted --guide-steps 40", "--dagger: not with --guide"},
           {"--dagger scripted --residual scripted", "--dagger: not with --residual"},
           {"--dagger scripted --actor-input-norm", "--actor-input-norm: needs --demos"}}) {
    const Result bad = RunCli("train --scenario learn-chase -q " + args + " --out " + out + "-bad");
    EXPECT_EQ(bad.exit_code, 2) << args << "\n" << bad.output;
    EXPECT_NE(bad.output.find(message), std::string::npos) << args << "\n" << bad.output;
  }
  EXPECT_FALSE(std::ifstream(out + "-bad/latest").good());
}

// The episode numbers of a run's metrics.csv, its whole rows only (a kill may
// tear the last one); -1 for a row whose first column is not a number.
std::vector<int> LoggedEpisodes(const std::string& run) {
  std::ifstream in(run + "/metrics.csv", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  std::vector<int> episodes;
  size_t at = text.find('\n');  // past the header
  while (at != std::string::npos) {
    const size_t end = text.find('\n', at + 1);
    if (end == std::string::npos) break;
    const std::string row = text.substr(at + 1, end - at - 1);
    episodes.push_back(row.empty() || !std::isdigit(row[0]) ? -1 : std::stoi(row));
    at = end;
  }
  return episodes;
}

// A resuming `train` killed at any moment (at startup, while it rewrites its
// logs, while it appends) loses no row of the checkpoint's episodes, and a
// final resume logs each episode once.
TEST(CliTest, KillingAResumingTrainLosesNoLogRow) {
  const std::string out = ::testing::TempDir() + "/kill_resume";
  std::system(("rm -rf " + out).c_str());
  const std::string args =
      "train --scenario learn-chase --envs 2 --hidden 16 --batch-size 32 --eval-every 2 "
      "--eval-episodes 2 --warmup 50 -q --out " +
      out;
  const Result first = RunCli(args + " --episodes 4");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::vector<int> kept = {0, 1, 2, 3};
  ASSERT_EQ(LoggedEpisodes(out), kept);
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  const std::string bin = std::string(dir ? dir : "build/bin") + "/auvhunt ";
  for (int k = 0; k < 12; ++k) {
    const double delay_s = 0.05 + 0.12 * k;
    const std::string kill = "{ " + bin + args + " --episodes 400 --resume > /dev/null 2>&1 & " +
                             "pid=$!; sleep " + std::to_string(delay_s) +
                             "; kill -9 $pid; wait $pid; } 2> /dev/null";
    std::system(kill.c_str());
    const std::vector<int> rows = LoggedEpisodes(out);
    ASSERT_GE(rows.size(), kept.size()) << "killed after " << delay_s << " s";
    for (size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(rows[i], static_cast<int>(i)) << "row " << i << ", killed after " << delay_s;
    }
  }
  const Result last = RunCli(args + " --episodes 8 --resume");
  ASSERT_EQ(last.exit_code, 0) << last.output;
  EXPECT_EQ(LoggedEpisodes(out), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
}

// No run is lost by a command: a folder that holds a run is refused without
// --resume or --overwrite, --overwrite moves it aside whole (also when killed
// right after the move), --resume needs a checkpoint, and pruning keeps the
// old run's checkpoints.
TEST(CliTest, OutRulesLoseNoRun) {
  const std::string out = ::testing::TempDir() + "/out_rules";
  std::system(("rm -rf " + out + "*").c_str());
  const std::string args =
      "train --scenario learn-chase --envs 2 --hidden 16 --batch-size 32 --eval-every 0 "
      "--warmup 50 -q --out " +
      out;
  const Result empty_resume = RunCli(args + " --episodes 2 --resume");
  EXPECT_EQ(empty_resume.exit_code, 2);
  EXPECT_NE(empty_resume.output.find("--resume: "), std::string::npos) << empty_resume.output;
  ASSERT_EQ(RunCli(args + " --episodes 3").exit_code, 0);
  const std::string first_ckpt = LatestCheckpoint(out);
  std::ifstream first_metrics(out + "/metrics.csv");
  const std::string metrics((std::istreambuf_iterator<char>(first_metrics)), {});
  const Result again = RunCli(args + " --episodes 2");
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.output.find("--resume"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_TRUE(std::filesystem::exists(first_ckpt));
  const Result check = RunCli(args + " --episodes 2 --overwrite --check");
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_FALSE(std::filesystem::exists(out + ".replaced-1"));  // --check moves nothing
  // Killed right after the move: the old run is whole under its new name.
  const char* dir = std::getenv("AUVHUNT_BIN_DIR");
  const std::string bin = std::string(dir ? dir : "build/bin") + "/auvhunt ";
  const int killed = std::system(
      ("AUVHUNT_FAULT=overwrite-moved " + bin + args + " --episodes 2 --overwrite > /dev/null 2>&1")
          .c_str());
  EXPECT_NE(killed, 0);
  ASSERT_TRUE(std::filesystem::exists(out + ".replaced-1/metrics.csv"));
  std::ifstream moved(out + ".replaced-1/metrics.csv");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(moved)), {}), metrics);
  EXPECT_TRUE(std::filesystem::exists(out + ".replaced-1/latest"));
  const Result fresh = RunCli(args + " --episodes 2 --overwrite");
  ASSERT_EQ(fresh.exit_code, 0) << fresh.output;
  EXPECT_TRUE(std::filesystem::exists(out + ".replaced-1/latest"));
  const Result resumed = RunCli(args + " --episodes 5 --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resumed from ckpt-000002 (episode 2)"), std::string::npos)
      << resumed.output;
  EXPECT_EQ(RunCli(args + " --episodes 5 --resume --overwrite").exit_code, 2);
}

// The on-policy learner from the command line: a short MAPPO run with the
// curriculum, its actors evaluated under the scenario's rule, and what it
// cannot be refused by name.
TEST(CliTest, TrainsMappoWithTheCurriculumAndEvaluatesIt) {
  const std::string out = ::testing::TempDir() + "/mappo_cli";
  std::system(("rm -rf " + out + "*").c_str());
  const std::string args =
      "train --algo mappo --curriculum capture --scenario training --envs 4 "
      "--rollout-steps 16 --hidden 16 --env-steps 192 --eval-every-steps 64 "
      "--eval-episodes 2 -q --out " +
      out;
  const Result trained = RunCli(args);
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  EXPECT_NE(trained.output.find("training mappo from scratch"), std::string::npos)
      << trained.output;
  EXPECT_NE(trained.output.find("curriculum capture"), std::string::npos) << trained.output;
  // Its training episodes are seeded from 10^9 · (seed + 1): none is an evaluation episode.
  std::ifstream state(LatestCheckpoint(out) + "/state.json");
  const std::string state_text((std::istreambuf_iterator<char>(state)), {});
  EXPECT_NE(state_text.find("\"episode_seed_base\": 2000000000"), std::string::npos) << state_text;
  const Result eval = RunCli("eval --checkpoint " + out +
                             " --scenario training --episodes 2 "
                             "--protocol frozen");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  struct Bad {
    std::string flags, expect;
  } bad[] = {
      {"train --algo mappo --curriculum capture --server 127.0.0.1:1 --out " + out + "-b",
       "--curriculum: not with --server"},
      {"train --algo mappo --curriculum /no/ladder.json --out " + out + "-b", "--curriculum"},
      {"train --algo mappo --curriculum " +
           WriteFile("bad_ladder.json", R"({"levels": [{"k": 1}]})") + " --out " + out + "-b",
       "levels[0].k: unknown field"},
      {"train --algo mappo --clip 3 --out " + out + "-b", "--clip"},
      {"train --algo sac --rollout-steps 8 --out " + out + "-b", "--rollout-steps"},
      {"train --algo mappo --residual scripted --out " + out + "-b", "from scratch"},
  };
  for (const Bad& b : bad) {
    const Result r = RunCli(b.flags + " --check");
    EXPECT_EQ(r.exit_code, 2) << b.flags << ": " << r.output;
    EXPECT_NE(r.output.find(b.expect), std::string::npos) << b.flags << ": " << r.output;
  }
}

// The bootstrap-dagger preset: its recipe is recorded in state.json, each of
// its parts can be left out, and what it cannot be is refused naming the flag,
// nothing written.
TEST(CliTest, BootstrapDaggerPresetRecordsItsRecipeAndLeavesPartsOut) {
  const std::string dir = ::testing::TempDir() + "/cli_bootstrap_dagger";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  const std::string demos = dir + "/chase.demos";
  const Result rec = RunCli(
      "demos --policy scripted-v2 --scenario learn-chase --episodes 4 --reward team "
      "--relative-bearing --evader-velocity -q --out " +
      demos);
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const std::string common =
      "train --preset bootstrap-dagger --scenario learn-chase --episodes 2 --envs 2 --hidden 16 "
      "--batch-size 32 --eval-every 0 -q ";
  const std::string with_demos = "--pretrain-actor-steps 20 --demos " + demos;
  auto state_of = [](const std::string& run) {
    std::ifstream in(LatestCheckpoint(run) + "/state.json");
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  const Result full = RunCli(common + with_demos + " --out " + dir + "/full");
  ASSERT_EQ(full.exit_code, 0) << full.output;
  EXPECT_NE(full.output.find("DAgger: scripted-v2 labels"), std::string::npos) << full.output;
  const std::string state = state_of(dir + "/full");
  for (const char* field :
       {"\"preset\": \"bootstrap-dagger\"", "\"dagger\": \"scripted-v2\"",
        "\"actor_input_norm\": true", "\"evader_velocity\": true", "\"relative_bearing\": true",
        "\"demo_fraction\": 0.25", "\"reward\": \"team\""}) {
    EXPECT_NE(state.find(field), std::string::npos) << field << "\n" << state;
  }
  const Result no_teacher = RunCli(common + "--leave-out dagger,input-norm " + with_demos +
                                   " --out " + dir + "/no-dagger");
  ASSERT_EQ(no_teacher.exit_code, 0) << no_teacher.output;
  const std::string sac = state_of(dir + "/no-dagger");
  for (const char* field : {"\"preset\": \"bootstrap-dagger -dagger -input-norm\"",
                            "\"dagger\": \"none\"", "\"actor_input_norm\": false"}) {
    EXPECT_NE(sac.find(field), std::string::npos) << field << "\n" << sac;
  }
  const Result no_demos =
      RunCli(common + "--leave-out demos,evader-velocity --out " + dir + "/no-demos");
  ASSERT_EQ(no_demos.exit_code, 0) << no_demos.output;
  const std::string bare = state_of(dir + "/no-demos");
  for (const char* field : {"\"demos\": \"\"", "\"evader_velocity\": false",
                            "\"actor_input_norm\": false", "\"dagger\": \"scripted-v2\""}) {
    EXPECT_NE(bare.find(field), std::string::npos) << field << "\n" << bare;
  }
  const std::string bad = dir + "/bad";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"", "--demos: preset bootstrap-dagger clones a demo file"},
           {"--leave-out demos --demos " + demos, "--demos: the preset's demos are left out"},
           {"--leave-out wings --demos " + demos, "--leave-out: bootstrap-dagger has no part"},
           {"--leave-out dagger,dagger --demos " + demos, "--leave-out: \"dagger\" named twice"},
           {"--leave-out evader-velocity --demos " + demos,
            "demos: episode.evader_velocity is true there but false here (--evader-velocity)"}}) {
    const Result r = RunCli(common + args + " --out " + bad);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  }
  const Result other = RunCli("train --scenario learn-chase --leave-out dagger -q --out " + bad);
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_NE(other.output.find("--leave-out: preset cpu-budget has no parts"), std::string::npos)
      << other.output;
  EXPECT_FALSE(std::ifstream(bad + "/latest").good());
}

// Demonstrations: recorded, trained from (with the fixes of
// docs/model.md#learning-from-the-scripted-hunters and a residual), and refused
// with the flag or field named when they cannot be used; a refused run writes
// nothing.
TEST(CliTest, DemosTrainAndRefuseWhatTheyCannotBe) {
  const std::string dir = ::testing::TempDir() + "/cli_demos";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  const std::string demos = dir + "/chase.demos";
  const Result rec = RunCli(
      "demos --policy scripted-fit --scenario learn-chase --episodes 4 "
      "--reward team -q --out " +
      demos);
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  EXPECT_NE(rec.output.find("4 episodes of scripted-fit on learn-chase"), std::string::npos)
      << rec.output;
  const std::string common =
      " --scenario learn-chase --episodes 2 --envs 2 --hidden 16 --batch-size 32 --eval-every 0 "
      "-q --demos " +
      demos + " ";
  const std::string out = dir + "/run";
  const Result train = RunCli(
      "train --preset bootstrap --pretrain-actor-steps 20 "
      "--pretrain-critic-steps 10 --actor-input-norm" +
      common + "--out " + out);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  std::ifstream state(LatestCheckpoint(out) + "/state.json");
  const std::string text((std::istreambuf_iterator<char>(state)), {});
  EXPECT_TRUE(std::filesystem::exists(LatestCheckpoint(out) + "/actor_input.pt"));
  for (const char* field :
       {"\"critic\": \"central\"", "\"critic_layer_norm\": true", "\"pretrain_actor_steps\": 20",
        "\"reward\": \"team\"", "\"actor_input_norm\": true"}) {
    EXPECT_NE(text.find(field), std::string::npos) << field << "\n" << text;
  }
  const Result eval = RunCli("eval --checkpoint " + out + " --scenario learn-chase --episodes 2");
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
  // Resuming without the demo file would silently drop the demo share.
  const Result undemoed = RunCli(
      "train --preset bootstrap --scenario learn-chase --episodes 3 --envs 2 --hidden 16 "
      "--batch-size 32 --eval-every 0 -q --resume --out " +
      out);
  EXPECT_EQ(undemoed.exit_code, 2) << undemoed.output;
  EXPECT_NE(undemoed.output.find("--demos: the checkpoint was trained with"), std::string::npos)
      << undemoed.output;

  // Residual actors: trained, then run through the same wrapper.
  const std::string plain =
      " --scenario learn-chase --episodes 2 --envs 2 --hidden 16 --batch-size 32 --eval-every 0 "
      "--warmup 50 -q ";
  const Result residual =
      RunCli("train --residual scripted-fit --reward team" + plain + "--out " + dir + "/residual");
  ASSERT_EQ(residual.exit_code, 0) << residual.output;
  const Result run = RunCli("run --policy learned --checkpoint " + dir +
                            "/residual --scenario learn-chase --episodes 2 -q");
  EXPECT_EQ(run.exit_code, 0) << run.output;

  struct Bad {
    std::string args, message;
  } bad[] = {
      {"--reward team --demo-fraction 1.5", "--demo-fraction: must be in [0, 1]"},
      {"--reward team --residual scripted --residual-scale 0",
       "--residual-scale: must be in (0, 1]"},
      {"--reward team --residual scripted --residual-scale 1.5",
       "--residual-scale: must be in (0, 1]"},
      {"--reward team --delay 0", "episode.delay.latency is 2 there but 0 here"},
      {"--reward shaped", "episode.reward is"},
      {"--reward team --residual scripted", "--demos: not with --residual"},
  };
  for (const auto& b : bad) {
    const Result r = RunCli("train " + b.args + common + "--out " + dir + "/bad");
    EXPECT_EQ(r.exit_code, 2) << b.args << "\n" << r.output;
    EXPECT_NE(r.output.find(b.message), std::string::npos) << b.args << "\n" << r.output;
  }
  const Result missing = RunCli("train --scenario learn-chase -q --demos " + dir +
                                "/none.demos --out " + dir + "/bad");
  EXPECT_NE(missing.output.find("--demos: "), std::string::npos) << missing.output;
  std::filesystem::copy_file(demos, dir + "/cut.demos");
  std::filesystem::resize_file(dir + "/cut.demos", std::filesystem::file_size(demos) - 1000);
  const Result cut = RunCli("train --scenario learn-chase --reward team -q --demos " + dir +
                            "/cut.demos --out " + dir + "/bad");
  EXPECT_NE(cut.output.find("truncated"), std::string::npos) << cut.output;
  EXPECT_FALSE(std::ifstream(dir + "/bad/latest").good());
  const Result note = RunCli(
      "run --scenario learn-chase --episodes 1 -q --reward team "
      "--team-potential --policy scripted-fit");
  EXPECT_EQ(note.exit_code, 0) << note.output;
  EXPECT_NE(note.output.find("no gap rule"), std::string::npos) << note.output;
  const Result needs_team = RunCli("run --scenario learn-chase --episodes 1 -q --team-potential");
  EXPECT_NE(needs_team.output.find("--team-potential: needs --reward team"), std::string::npos)
      << needs_team.output;
}

TEST(CliTest, LayoutCommandsGoThroughTheServer) {
  testing::ServerProcess server;
  ASSERT_GT(server.port(), 0);
  const std::string good = std::string(AUVHUNT_SCENARIO_DIR) + "/test-a.json";
  const Result ok = RunCli("layout validate '" + good + "' --server " + server.address());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const Result show = RunCli("layout show '" + good + "' --server " + server.address());
  EXPECT_EQ(show.exit_code, 0) << show.output;
  EXPECT_NE(show.output.find("\"perception_m\""), std::string::npos) << "defaults filled in";
  const std::string bad = WriteFile("bad_layout.json", R"({"hunters": [[1,1,1]]})");
  const Result refused = RunCli("layout validate '" + bad + "' --server " + server.address());
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.output.find("evader"), std::string::npos) << refused.output;
}

// Without --server, `layout validate` is `validate` and `layout show` reads
// the file here: no world server needed.
TEST(CliTest, LayoutCommandsWorkHereWithoutAServer) {
  const std::string good = std::string(AUVHUNT_SCENARIO_DIR) + "/test-a.json";
  const Result validated = RunCli("layout validate '" + good + "'");
  EXPECT_EQ(validated.exit_code, 0) << validated.output;
  EXPECT_EQ(validated.output, RunCli("validate '" + good + "'").output);
  const Result show = RunCli("layout show '" + good + "'");
  EXPECT_EQ(show.exit_code, 0) << show.output;
  EXPECT_NE(show.output.find("\"perception_m\""), std::string::npos) << "defaults filled in";
  const std::string bad = WriteFile("bad_layout_here.json", R"({"hunters": [[1,1,1]]})");
  const Result refused = RunCli("layout validate '" + bad + "'");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.output.find("evader"), std::string::npos) << refused.output;
}

// The commands that take --server reach a TLS server with a bearer token
// (certificate made by Debian's openssl at test time).
TEST(CliTest, ServerCommandsSpeakTlsAndTokens) {
  const std::string cert = WriteFile("tls_server.pem", "");
  const std::string key = WriteFile("tls_server.key", "");
  ASSERT_EQ(std::system(("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=server "
                         "-addext subjectAltName=IP:127.0.0.1 -keyout '" +
                         key + "' -out '" + cert + "' > /dev/null 2>&1")
                            .c_str()),
            0);
  const std::string tokens = WriteFile("tls_tokens", "cli-token\n");
  const std::string wrong = WriteFile("tls_wrong", "not-the-token\n");
  testing::ServerProcess server(
      0, {"--tls-cert", cert, "--tls-key", key, "--auth-token-file", tokens});
  ASSERT_GT(server.port(), 0);
  const std::string good = std::string(AUVHUNT_SCENARIO_DIR) + "/test-a.json";
  const std::string tls = " --server " + server.address() + " --tls-ca '" + cert + "'";
  const Result ok =
      RunCli("layout validate '" + good + "'" + tls + " --auth-token-file '" + tokens + "'");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const Result refused =
      RunCli("layout validate '" + good + "'" + tls + " --auth-token-file '" + wrong + "'");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("authorization"), std::string::npos) << refused.output;
  const Result run = RunCli(
      "run --policy scripted --scenario training --episodes 1"
      " -q" +
      tls + " --auth-token-file '" + tokens + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const Result no_token = RunCli("run --policy scripted --scenario training --episodes 1 -q" + tls);
  EXPECT_NE(no_token.exit_code, 0);
  EXPECT_NE(no_token.output.find("authorization"), std::string::npos) << no_token.output;
}

}  // namespace
}  // namespace auvhunt

namespace auvhunt {
namespace {

// The rows of a compare folder's table.csv without the wall-time column.
std::vector<std::string> TableRows(const std::string& dir) {
  std::istringstream in(ReadFile(dir + "/table.csv"));
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line)) rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

// The "successes" column of `method` on `scenario` in table.csv (−1 if absent).
int TableSuccesses(const std::string& dir, const std::string& method, const std::string& scenario) {
  for (const std::string& row : TableRows(dir)) {
    if (row.rfind(method + "," + scenario + ",", 0) != 0) continue;
    std::istringstream fields(row);
    std::string field;
    for (int k = 0; k < 5 && std::getline(fields, field, ','); ++k) {
    }
    return std::stoi(field);
  }
  return -1;
}

// Episode 0 of compare folder `dir`'s cell `name` and the outcome and steps of
// its recorded trajectory, as "outcome/steps" each.
std::pair<std::string, std::string> CellAndTrajectory(const std::string& dir,
                                                      const std::string& name) {
  const auto cell = nlohmann::json::parse(ReadFile(dir + "/cells/" + name + ".json"));
  const auto trajectory = nlohmann::json::parse(ReadFile(dir + "/trajectories/" + name + ".json"));
  const auto& first = cell.at("episodes").at(0);
  return {
      first.at("outcome").get<std::string>() + "/" + std::to_string(first.at("steps").get<int>()),
      trajectory.at("outcome").get<std::string>() + "/" +
          std::to_string(trajectory.at("steps").get<int>())};
}

// `auvhunt compare` on a small grid: its table agrees with `auvhunt run` and
// `auvhunt eval` for the same episodes, a restart keeps the finished cells,
// and the same grid over a world server gives the same numbers.
TEST(CompareTest, TablesAgreeWithRunAndEvalInProcessAndOverAServer) {
  const std::string root = ::testing::TempDir() + "/compare";
  std::system(("rm -rf " + root).c_str());
  const std::string run = root + "/tiny-sac";
  const Result train = RunCli(
      "train --scenario training --episodes 2 --envs 2 --warmup 50 --hidden 16 --batch-size 32 "
      "--eval-every 0 -q --out " +
      run);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const std::string grid = " --methods scripted-v2," + run +
                           " --scenarios training,test-b --episodes 4 --envs 2 -q --out ";
  const Result first = RunCli("compare" + grid + root + "/local");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  for (const char* name : {"table.md", "table.csv", "success.png", "steps.png"}) {
    EXPECT_TRUE(std::filesystem::exists(root + "/local/" + name)) << name;
  }
  EXPECT_EQ(TableRows(root + "/local").size(), 1u + 4u);
  // Every cell's trajectory figure shows its own episode 0.
  for (const char* name :
       {"scripted-v2__training", "scripted-v2__test-b", "tiny-sac__training", "tiny-sac__test-b"}) {
    EXPECT_TRUE(std::filesystem::exists(root + "/local/trajectories/" + name + ".png")) << name;
    const auto [cell, trajectory] = CellAndTrajectory(root + "/local", name);
    EXPECT_EQ(cell, trajectory) << name;
  }
  EXPECT_NE(ReadFile(root + "/local/table.md").find("| scripted-v2 | test-b |"), std::string::npos);
  // One viewer page per cell and one per scenario with both methods, linked from table.md.
  for (const char* page :
       {"scripted-v2__training", "tiny-sac__test-b", "all__training", "all__test-b"}) {
    const std::string html = ReadFile(root + "/local/trajectories/" + page + ".html");
    EXPECT_NE(html.find("id=\"auvhunt-data\""), std::string::npos) << page;
    EXPECT_NE(
        ReadFile(root + "/local/table.md").find(std::string("trajectories/") + page + ".html"),
        std::string::npos)
        << page;
  }

  // The cells are the episodes `run` and `eval` give for the same protocol.
  const Result runs = RunCli(
      "run --policy scripted-v2 --scenario test-b --episodes 4 --protocol frozen --envs 2 "
      "-q --json");
  ASSERT_EQ(runs.exit_code, 0) << runs.output;
  int captures = 0;
  for (size_t at = runs.output.find("\"capture\""); at != std::string::npos;
       at = runs.output.find("\"capture\"", at + 1)) {
    ++captures;
  }
  EXPECT_EQ(TableSuccesses(root + "/local", "scripted-v2", "test-b"), captures);
  const Result eval =
      RunCli("eval --checkpoint " + run + " --scenario training --episodes 4 --envs 2");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const int learned = TableSuccesses(root + "/local", "tiny-sac", "training");
  EXPECT_NE(eval.output.find(", " + std::to_string(learned) + " of 4)"), std::string::npos)
      << eval.output;

  // A restart with the same --out keeps every finished cell.
  const Result again = RunCli("compare" + grid + root + "/local");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const std::string cells = ReadFile(root + "/local/cells/scripted-v2__test-b.json");
  EXPECT_FALSE(cells.empty());

  testing::ServerProcess server;
  ASSERT_GT(server.port(), 0);
  const Result remote = RunCli("compare" + grid + root + "/remote --server " + server.address());
  ASSERT_EQ(remote.exit_code, 0) << remote.output;
  EXPECT_EQ(TableRows(root + "/remote"), TableRows(root + "/local"));
  EXPECT_EQ(CellAndTrajectory(root + "/remote", "tiny-sac__test-b"),
            CellAndTrajectory(root + "/local", "tiny-sac__test-b"));
}

// Under finetune a run folder keeps learning (the cell is what `eval
// --protocol finetune` gives, its trajectory shows the team fine-tuning ended
// with) and the scripted hunters, which do not learn, run their frozen
// episodes.
TEST(CompareTest, FinetuneCellsKeepLearningAndBaselinesRunFrozen) {
  const std::string root = ::testing::TempDir() + "/compare_finetune";
  std::system(("rm -rf " + root).c_str());
  const std::string run = root + "/chase";
  const Result train = RunCli(
      "train --scenario learn-chase --episodes 2 --envs 2 --warmup 50 --hidden 16 --batch-size 32 "
      "--eval-every 0 -q --out " +
      run);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const std::string grid =
      " --methods scripted," + run + " --scenarios learn-chase --episodes 3 --envs 2 -q --out ";
  const Result finetune = RunCli("compare" + grid + root + "/finetune --protocol finetune");
  ASSERT_EQ(finetune.exit_code, 0) << finetune.output;
  const Result frozen = RunCli("compare" + grid + root + "/frozen");
  ASSERT_EQ(frozen.exit_code, 0) << frozen.output;
  std::vector<std::string> tuned = TableRows(root + "/finetune"),
                           fixed = TableRows(root + "/frozen");
  ASSERT_EQ(tuned.size(), 3u);
  ASSERT_EQ(fixed.size(), 3u);
  EXPECT_EQ(tuned[1].replace(tuned[1].find(",finetune,"), 10, ",frozen,"), fixed[1]);
  EXPECT_NE(ReadFile(root + "/finetune/cells/scripted-v1__learn-chase.json").find("does not learn"),
            std::string::npos);

  EXPECT_TRUE(std::filesystem::exists(run + "/finetune-learn-chase/actors/actors.bin"));
  EXPECT_TRUE(std::filesystem::exists(root + "/finetune/trajectories/chase__learn-chase.png"));
  const Result tuned_team = RunCli("eval --checkpoint " + run +
                                   "/finetune-learn-chase/actors --scenario learn-chase "
                                   "--episodes 1 --envs 2");
  ASSERT_EQ(tuned_team.exit_code, 0) << tuned_team.output;
  const Result eval = RunCli("eval --checkpoint " + run +
                             " --scenario learn-chase --episodes 3 --envs 2 --protocol finetune");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const int learned = TableSuccesses(root + "/finetune", "chase", "learn-chase");
  EXPECT_NE(eval.output.find(", " + std::to_string(learned) + " of "), std::string::npos)
      << eval.output;
}

// Bad methods, actors for another team, an unreachable server and an
// --out that cannot be written: clear errors, finished cells kept.
TEST(CompareTest, RefusesWhatItCannotCompareAndKeepsFinishedCells) {
  const std::string root = ::testing::TempDir() + "/compare_bad";
  std::system(("rm -rf " + root).c_str());
  const std::string chase = root + "/chase";
  const Result train = RunCli(
      "train --scenario learn-chase --episodes 2 --envs 2 --warmup 50 --hidden 16 --batch-size 32 "
      "--eval-every 0 -q --out " +
      chase);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  struct Bad {
    std::string args, message;
  } bad[] = {
      {"--methods scripted,dijkstra --scenarios training", "--methods: unknown \"dijkstra\""},
      {"--methods scripted --scenarios training --protocol online", "--protocol: unknown"},
      {"--methods scripted --scenarios training --trajectory-episode 2",
       "--trajectory-episode: must be in [0, --episodes) = [0, 2)"},
      {"--methods scripted --scenarios nowhere", "nowhere"},
      {"--methods scripted," + chase + " --scenarios training", "chase on training: "},
      {"--methods scripted," + chase + " --scenarios training",
       "cannot drive training: num_hunters"},
  };
  for (const auto& b : bad) {
    const Result r =
        RunCli("compare " + b.args + " --episodes 2 --envs 2 -q --no-plots --out " + root + "/out");
    EXPECT_EQ(r.exit_code, 2) << b.args << "\n" << r.output;
    EXPECT_NE(r.output.find(b.message), std::string::npos) << b.args << "\n" << r.output;
  }
  // The scripted cell finished before the learned one failed: it is kept.
  EXPECT_TRUE(std::filesystem::exists(root + "/out/cells/scripted-v1__training.json"));
  const Result unreachable = RunCli(
      "compare --methods scripted --scenarios training --episodes 2 -q --no-plots "
      "--server 127.0.0.1:1 --out " +
      root + "/remote");
  EXPECT_EQ(unreachable.exit_code, 2) << unreachable.output;
  EXPECT_NE(unreachable.output.find("no world server answered at 127.0.0.1:1 within 10 s"),
            std::string::npos)
      << unreachable.output;

  // An --out whose table cannot be written (a folder stands where the file
  // goes): an error naming --out, the cells kept.
  std::filesystem::create_directories(root + "/out/table.csv/x");
  const Result blocked = RunCli(
      "compare --methods scripted --scenarios training --episodes 2 --envs 2 -q --no-plots --out " +
      root + "/out");
  EXPECT_EQ(blocked.exit_code, 2) << blocked.output;
  EXPECT_NE(blocked.output.find("--out: "), std::string::npos) << blocked.output;
  EXPECT_TRUE(std::filesystem::exists(root + "/out/cells/scripted-v1__training.json"));
  const Result nowhere =
      RunCli("compare --methods scripted --scenarios training --episodes 2 -q --out " + root +
             "/out/cells/scripted-v1__training.json/sub");
  EXPECT_EQ(nowhere.exit_code, 2) << nowhere.output;
  EXPECT_NE(nowhere.output.find("--out: "), std::string::npos) << nowhere.output;
}

}  // namespace
}  // namespace auvhunt
