// The run folder's rules (learner/run_folder.h): nothing a command does loses
// a run.
#include "learner/run_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace auvhunt::learner {
namespace {

namespace fs = std::filesystem;

TEST(RunFolderTest, OnlyTheRunsOwnFilesCount) {
  const fs::path dir = fs::path(testing::TempDir()) / "folder_rules";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "train.log") << "the service's log\n";
  EXPECT_FALSE(HoldsRun(dir.string()));
  EXPECT_TRUE(PrepareRunFolder(dir.string(), false, false).ok());
  std::ofstream(dir / "metrics.csv") << "episode\n";
  EXPECT_TRUE(HoldsRun(dir.string()));
}

TEST(RunFolderTest, RefusesAndMovesAsideButNeverDeletes) {
  const fs::path dir = fs::path(testing::TempDir()) / "folder_move";
  fs::remove_all(dir);
  for (int n = 1; n <= 2; ++n) fs::remove_all(dir.string() + ".replaced-" + std::to_string(n));
  fs::create_directories(dir / "checkpoints");
  std::ofstream(dir / "metrics.csv") << "episode\n0\n";
  auto refused = PrepareRunFolder(dir.string(), false, false);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("--resume"), std::string::npos);
  EXPECT_NE(refused.status().message().find("--overwrite"), std::string::npos);
  EXPECT_TRUE(PrepareRunFolder(dir.string(), false, true, /*dry_run=*/true).ok());
  EXPECT_TRUE(fs::exists(dir / "metrics.csv"));
  auto moved = PrepareRunFolder(dir.string() + "/", false, true);
  ASSERT_TRUE(moved.ok()) << moved.status();
  EXPECT_EQ(moved->moved_to, dir.string() + ".replaced-1");
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_TRUE(fs::exists(dir.string() + ".replaced-1/metrics.csv"));
  fs::create_directories(dir);
  std::ofstream(dir / "latest") << "ckpt-000001\n";
  EXPECT_EQ(PrepareRunFolder(dir.string(), false, true)->moved_to, dir.string() + ".replaced-2");
  EXPECT_TRUE(fs::exists(dir.string() + ".replaced-1/metrics.csv"));
}

TEST(RunFolderTest, ResumeNeedsACheckpoint) {
  const fs::path dir = fs::path(testing::TempDir()) / "folder_resume";
  fs::remove_all(dir);
  auto none = PrepareRunFolder(dir.string(), true, false);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("--resume"), std::string::npos);
  fs::create_directories(dir / "checkpoints" / "ckpt-000004");
  std::ofstream(dir / "checkpoints" / "ckpt-000004" / "state.json") << "{}";
  std::ofstream(dir / "latest") << "ckpt-000004\n";
  EXPECT_TRUE(PrepareRunFolder(dir.string(), true, false).ok());
  EXPECT_EQ(PrepareRunFolder(dir.string(), true, true).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace auvhunt::learner
