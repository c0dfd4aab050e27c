// Specimen files are verified as they load: a flipped bit, a non-finite value or counts that do
// not agree are refused with the file's name, never loaded as a valid, wrong specimen.
#include "../support/errors.hpp"
#include "../support/specimens.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/specimen_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

namespace g0lab::io {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

// The message of loading `file`, or "" when it loads.
std::string load_error(const fs::path& file) {
  return test::message_of<RunError>([&] { load_specimen(file); });
}

TEST(SpecimenFile, AnyFlippedBitIsRefused) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_flipped";
  save_specimen(test::generated_specimen(40, 1.5, 3), file);
  const std::string intact = bytes_of(file);
  EXPECT_EQ(load_error(file), "");
  // Every 97th byte in turn, each time one bit: the magic, the templates, the clump arrays, the
  // walls, the history and the checksum itself.
  for (std::size_t at = 0; at < intact.size(); at += 97) {
    std::string flipped = intact;
    flipped[at] = static_cast<char>(flipped[at] ^ (1 << (at % 8)));
    write_bytes(file, flipped);
    const std::string what = load_error(file);
    EXPECT_NE(what, "") << "a bit flipped at byte " << at << " loaded";
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
  }
  write_bytes(file, intact.substr(0, intact.size() / 2));
  EXPECT_NE(load_error(file).find("corrupted"), std::string::npos);
  write_bytes(file, "");
  EXPECT_NE(load_error(file).find("not a g0lab specimen file"), std::string::npos);
  fs::remove(file);
}

TEST(SpecimenFile, ANonFiniteCoordinateIsRefusedNamingTheClump) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_nan";
  Specimen s = test::generated_specimen(40, 1.5, 3);
  s.clumps.position[12][1] = std::numeric_limits<double>::quiet_NaN();
  save_specimen(s, file);
  EXPECT_NE(load_error(file).find("clump 12 has a non-finite position"), std::string::npos);
  fs::remove(file);
}

// Files of version 1 (no checksum) still load, to the same state.
TEST(SpecimenFile, VersionOneFilesStillLoad) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_v1";
  const Specimen s = test::generated_specimen(40, 1.5, 3);
  save_specimen(s, file);
  std::string v1 = bytes_of(file);
  v1[7] = '1';
  v1.resize(v1.size() - 8);
  write_bytes(file, v1);
  const Specimen loaded = load_specimen(file);
  EXPECT_EQ(loaded.clumps.position, s.clumps.position);
  fs::remove(file);
}

} // namespace
} // namespace g0lab::io
