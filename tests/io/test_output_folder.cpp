// An output folder that cannot take the results is refused before any work, naming it.
#include "../support/errors.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace g0lab::io {
namespace {

namespace fs = std::filesystem;

std::string refusal(const fs::path& dir) {
  return test::message_of<RunError>([&] { prepare_output_folder(dir); });
}

TEST(OutputFolder, UnusableFoldersAreRefusedByName) {
  EXPECT_NE(refusal("").find("empty name"), std::string::npos);
  EXPECT_NE(refusal("/proc/g0lab-x").find("cannot create the output folder /proc/g0lab-x"),
            std::string::npos);
  const fs::path file = fs::temp_directory_path() / "g0lab_test_output_is_a_file";
  std::ofstream(file) << "x";
  EXPECT_NE(refusal(file).find("is a file"), std::string::npos);
  fs::remove(file);
  const fs::path dir = fs::temp_directory_path() / "g0lab_test_output_folder" / "a" / "b";
  EXPECT_EQ(refusal(dir), "");
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_TRUE(fs::is_empty(dir)) << "the write check leaves nothing behind";
  fs::remove_all(fs::temp_directory_path() / "g0lab_test_output_folder");
}

} // namespace
} // namespace g0lab::io
