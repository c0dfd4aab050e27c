// Specimen files are verified as they load: a flipped bit, a non-finite value or counts that do
// not agree are refused with the file's name, never loaded as a valid, wrong specimen.
#include "../support/errors.hpp"
#include "../support/specimens.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/specimen_file.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>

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

// The checksum is zlib's CRC-32 of the payload (the standard check value of "123456789" is
// 0xCBF43926), stored in the last 4 bytes.
TEST(SpecimenFile, EndsInTheCrc32OfItsPayload) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_crc";
  save_specimen(test::generated_specimen(40, 1.5, 3), file);
  const std::string bytes = bytes_of(file);
  EXPECT_EQ(bytes.substr(0, 8), "G0LABSP3");
  std::uint32_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 4, 4);
  const auto payload = reinterpret_cast<const Bytef*>(bytes.data());
  EXPECT_EQ(stored, crc32(crc32(0L, Z_NULL, 0), payload, static_cast<uInt>(bytes.size() - 4)));
  const char* check = "123456789";
  EXPECT_EQ(crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(check), 9), 0xCBF43926u);
  fs::remove(file);
}

// Files of versions 1 (no checksum) and 2 (an 8-byte checksum of an earlier hash) still load, to
// the same state.
TEST(SpecimenFile, VersionOneAndTwoFilesStillLoad) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_v1";
  const Specimen s = test::generated_specimen(40, 1.5, 3);
  save_specimen(s, file);
  std::string payload = bytes_of(file);
  payload.resize(payload.size() - 4);
  std::string v1 = payload, v2 = payload + "12345678";
  v1[7] = '1';
  v2[7] = '2';
  for (const std::string& old : {v1, v2}) {
    write_bytes(file, old);
    EXPECT_EQ(load_specimen(file).clumps.position, s.clumps.position);
  }
  fs::remove(file);
}

} // namespace
} // namespace g0lab::io
