// The run's CSV logs: a resumed log keeps the rows of the episodes before the
// checkpoint (and eval.csv the evaluations made up to it), and it replaces the
// file by a rename instead of truncating it in place.
#include "learner/train_log.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace auvhunt::learner {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

ino_t Inode(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

TEST(CsvLogTest, AResumedLogKeepsTheRowsBeforeTheCheckpointAndAppends) {
  const std::string path = ::testing::TempDir() + "/csv_log_metrics.csv";
  Write(path, "episode,x\n0,a\n1,b\n2,c\n3,d\n");
  const ino_t before = Inode(path);
  KeptRows kept;
  kept.max_rows = 2;
  auto log = CsvLog::Open(path, "episode,x", kept);
  ASSERT_TRUE(log.ok()) << log.status();
  EXPECT_EQ(Read(path), "episode,x\n0,a\n1,b\n");
  EXPECT_NE(Inode(path), before) << "replaced by a rename, not truncated in place";
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  (*log)->Row("2,z");
  EXPECT_EQ(Read(path), "episode,x\n0,a\n1,b\n2,z\n");
}

TEST(CsvLogTest, EvaluationsAfterTheCheckpointAreDropped) {
  const std::string path = ::testing::TempDir() + "/csv_log_eval.csv";
  Write(path, "episode,success\n100,0.1\n200,0.2\n300,0.3\n");
  KeptRows kept;
  kept.max_rows = 10;
  kept.max_first_column = 250;  // the checkpoint's episodes
  ASSERT_TRUE(CsvLog::Open(path, "episode,success", kept).ok());
  EXPECT_EQ(Read(path), "episode,success\n100,0.1\n200,0.2\n");
}

TEST(CsvLogTest, AFreshLogHoldsOnlyItsHeaderAndATornLastRowIsDropped) {
  const std::string path = ::testing::TempDir() + "/csv_log_fresh.csv";
  Write(path, "episode,x\n0,a\n");
  ASSERT_TRUE(CsvLog::Open(path, "episode,x", KeptRows{}).ok());
  EXPECT_EQ(Read(path), "episode,x\n");
  Write(path, "episode,x\n0,a\n1,b\n2");  // killed mid-row
  KeptRows kept;
  kept.max_rows = 3;
  ASSERT_TRUE(CsvLog::Open(path, "episode,x", kept).ok());
  EXPECT_EQ(Read(path), "episode,x\n0,a\n1,b\n");
}

// A column the header gained since the rows were written (the rank column
// of a one-process run resumed on ranks) is filled in on every kept row; a
// torn last row stays dropped.
TEST(CsvLogTest, AKeptRowGainsTheNewColumnsValueAndATornRowStaysDropped) {
  const std::string path = ::testing::TempDir() + "/csv_log_suffix.csv";
  Write(path, "episode,x\n0,a\n1,b\n2");  // killed mid-row
  KeptRows kept;
  kept.max_rows = 3;
  kept.row_suffix = ",0";
  auto log = CsvLog::Open(path, "episode,x,rank", kept);
  ASSERT_TRUE(log.ok()) << log.status();
  (*log)->Row("2,c,1");
  EXPECT_EQ(Read(path), "episode,x,rank\n0,a,0\n1,b,0\n2,c,1\n");
}

TEST(CsvLogTest, AnUnwritablePathIsAnErrorNamingIt) {
  const std::string dir = ::testing::TempDir() + "/csv_log_missing_dir/x/metrics.csv";
  auto log = CsvLog::Open(dir, "episode", KeptRows{});
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.status().message().find("csv_log_missing_dir"), std::string::npos) << log.status();
}

// The progress line shows a temperature only where one is trained, and the
// ETA never runs past the wall-time cap.
TEST(ProgressLineTest, ShowsNoTemperatureItDoesNotTrainAndAnEtaWithinTheCap) {
  ProgressInfo p;
  p.episodes = 66;
  p.target = 4000;
  p.alpha = 0.0;
  p.alpha_name = "";
  p.eta_s = 5400;
  const std::string imitation = ProgressLine(p);
  EXPECT_EQ(imitation.find("alpha"), std::string::npos) << imitation;
  p.alpha_name = "alpha";
  p.alpha = 0.25;
  EXPECT_NE(ProgressLine(p).find("| alpha 0.250 |"), std::string::npos) << ProgressLine(p);
  // 3934 episodes at 1.4 s each, but 45 min of cap of which 3 are gone.
  EXPECT_DOUBLE_EQ(EtaSeconds(1.4, 3934, 45 * 60, 180), 42 * 60);
  EXPECT_DOUBLE_EQ(EtaSeconds(1.4, 100, 45 * 60, 180), 140);  // the rate's, within the cap
  EXPECT_DOUBLE_EQ(EtaSeconds(1.4, 100, 0, 180), 140);        // no cap
  EXPECT_DOUBLE_EQ(EtaSeconds(1.4, 100, 60, 180), 0);         // past the cap
}

}  // namespace
}  // namespace auvhunt::learner
