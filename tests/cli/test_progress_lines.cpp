// Progress where the output is not a terminal (a file, a Slurm job's log): a running stage prints
// a plain, timestamped line when it starts and then every --progress-interval seconds, so that
// a log shows that work goes on. The tests' pipe is not a terminal.
#include "../support/command_line.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <unistd.h>

namespace g0lab::test {
namespace {

namespace fs = std::filesystem;

// The stage lines of a run's output: (task, stage) of each.
std::vector<std::pair<std::string, std::string>> stage_lines(const std::string& output) {
  static const std::regex line(
      R"(^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d ([a-z ]+): ([a-z-]+) step \d+, )"
      R"(p -?[0-9.]+ kPa, e [0-9.]+, ratio (?:[0-9.e+-]+|inf), \d+ steps/s$)");
  std::vector<std::pair<std::string, std::string>> found;
  std::istringstream in(output);
  for (std::string text; std::getline(in, text);) {
    std::smatch m;
    if (std::regex_search(text, m, line))
      found.emplace_back(m[1], m[2]);
  }
  return found;
}

TEST(ProgressLines, APreparationInALogPrintsEachStageAndThenAtTheInterval) {
  const fs::path dir = fresh_folder("progress_prepare");
  const fs::path in = dir / "specimen.toml";
  std::ofstream(in) << "[specimen]\nparticles = 40\naspect_ratio = 1.0\n";
  // Interval 0: every history row prints, so each stage prints more than one line.
  const Outcome every = run_g0lab("--threads 1 prepare " + in.string() + " -o " +
                                  (dir / "every").string() + " --progress-interval 0");
  ASSERT_EQ(every.code, 0) << every.output;
  const auto rows = stage_lines(every.output);
  std::set<std::string> stages;
  for (const auto& [task, stage] : rows) {
    EXPECT_EQ(task, "prepare");
    stages.insert(stage);
  }
  EXPECT_TRUE(stages.count("compress-locked") && stages.count("compress") && stages.count("rest"))
      << every.output;
  EXPECT_GT(rows.size(), stages.size()) << every.output;
  EXPECT_EQ(every.output.find("\r"), std::string::npos) << "no terminal line in a log";

  // A long interval: one line per stage, at its start.
  const Outcome sparse = run_g0lab("--threads 1 prepare " + in.string() + " -o " +
                                   (dir / "sparse").string() + " --progress-interval 1e6");
  ASSERT_EQ(sparse.code, 0) << sparse.output;
  const auto starts = stage_lines(sparse.output);
  std::set<std::string> seen;
  for (const auto& [task, stage] : starts)
    EXPECT_TRUE(seen.insert(stage).second) << "a second line of stage " << stage;
  EXPECT_EQ(seen, stages);
  fs::remove_all(dir);
}

TEST(ProgressLines, ANegativeIntervalIsRefusedByName) {
  const fs::path dir = fresh_folder("progress_refused");
  const fs::path in = dir / "specimen.toml";
  std::ofstream(in) << "[specimen]\nparticles = 40\n";
  const Outcome o = run_g0lab("prepare " + in.string() + " -o " + (dir / "out").string() +
                              " --progress-interval -1");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.output.find("--progress-interval"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

} // namespace
} // namespace g0lab::test
