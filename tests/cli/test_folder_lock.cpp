// One writer per result folder: a study holds DIR/study.lock (and every chain's lock), a cluster
// task DIR/chain-K.lock. A second run is refused with exit 4 naming the holder's host and pid;
// the lock file of a run that died (its text left, its flock released by the kernel) is taken
// over with a warning.
#include "../support/command_line.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/folder_lock.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace g0lab::test {
namespace {

namespace fs = std::filesystem;

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(FolderLock, ASecondHolderIsRefusedWithTheFirstOnesHostAndPid) {
  const fs::path dir = fresh_folder("lock_unit");
  std::string taken_over;
  {
    const io::FolderLock first(dir / "study.lock", taken_over);
    EXPECT_TRUE(taken_over.empty());
    EXPECT_EQ(text_of(dir / "study.lock"), io::host_name() + " " + std::to_string(getpid()) + "\n");
    try {
      const io::FolderLock second(dir / "study.lock", taken_over);
      FAIL() << "a second lock on the same file was granted";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("in use by another g0lab run"), std::string::npos) << what;
      EXPECT_NE(what.find("pid " + std::to_string(getpid())), std::string::npos) << what;
      EXPECT_NE(what.find("study.lock"), std::string::npos) << what;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "study.lock")) << "a released lock leaves no file";
  fs::remove_all(dir);
}

TEST(FolderLock, TheFileOfARunThatDiedIsTakenOverAndNamed) {
  const fs::path dir = fresh_folder("lock_stale");
  std::ofstream(dir / "study.lock") << "node7 4194301\n"; // its holder died: no flock on it
  std::string taken_over;
  const io::FolderLock lock(dir / "study.lock", taken_over);
  EXPECT_EQ(taken_over, "host node7, pid 4194301");
  EXPECT_EQ(text_of(dir / "study.lock"), io::host_name() + " " + std::to_string(getpid()) + "\n");
  fs::remove_all(dir);
}

const std::string tiny_study = "[base.specimen]\nparticles = 60\n[[series]]\nsweep = \"base\"\n";

TEST(FolderLock, AStudyOnAFolderInUseStopsAndOneOnALeftLockRunsWithAWarning) {
  const fs::path dir = fresh_folder("lock_study");
  std::ofstream(dir / "study.toml") << tiny_study;
  const std::string study =
      "--threads 1 study " + (dir / "study.toml").string() + " -o " + (dir / "out").string();
  fs::create_directories(dir / "out");
  std::string taken_over;
  {
    // This process holds the folder, as a running study would.
    const io::FolderLock holder(dir / "out" / "study.lock", taken_over);
    const Outcome refused = run_g0lab(study);
    EXPECT_EQ(refused.code, 4) << refused.output;
    EXPECT_NE(refused.output.find("pid " + std::to_string(getpid())), std::string::npos)
        << refused.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "plan.json")) << "the refused run wrote nothing";
  }
  // A chain task of the same folder meets a whole run's chain locks too.
  {
    const io::FolderLock chain(dir / "out" / "chain-0.lock", taken_over);
    EXPECT_EQ(run_g0lab(study).code, 4);
  }
  std::ofstream(dir / "out" / "study.lock") << "node7 4194301\n"; // left by a killed run
  const Outcome resumed = run_g0lab(study);
  EXPECT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("took over the lock of a run that stopped without releasing it "
                                "(host node7, pid 4194301)"),
            std::string::npos)
      << resumed.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "results.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "study.lock"));
  EXPECT_FALSE(fs::exists(dir / "out" / "chain-0.lock"));
  fs::remove_all(dir);
}

} // namespace
} // namespace g0lab::test
