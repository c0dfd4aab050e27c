// Specimen files are verified as they load: a flipped bit, a non-finite value or counts that do
// not agree are refused with the file's name, never loaded as a valid, wrong specimen.
#include "../support/errors.hpp"
#include "../support/periodic_specimens.hpp"
#include "../support/specimens.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/specimen_file.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>

#include <filesystem>
#include <fstream>
#include <functional>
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
  std::string intact;
  // Walled (version 3) and periodic (version 4, the cell after the walls).
  for (const Specimen& s :
       {test::generated_specimen(40, 1.5, 3), test::periodic_specimen(40, 1.5, 3, 0.9, 0.2)}) {
    save_specimen(s, file);
    intact = bytes_of(file);
    EXPECT_EQ(load_error(file), "");
    // Every 97th byte in turn, each time one bit: the magic, the templates, the clump arrays,
    // the walls, the history and the checksum itself.
    for (std::size_t at = 0; at < intact.size(); at += 97) {
      std::string flipped = intact;
      flipped[at] = static_cast<char>(flipped[at] ^ (1 << (at % 8)));
      write_bytes(file, flipped);
      const std::string what = load_error(file);
      EXPECT_NE(what, "") << "a bit flipped at byte " << at << " loaded";
      EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    }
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

// A periodic specimen (version 4) loads with its cell, every double the same bits: saved again,
// it gives the same bytes.
TEST(SpecimenFile, APeriodicCellReadsBackBitForBit) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_periodic";
  Specimen s = test::periodic_specimen(40, 1.5, 3, 0.9, 0.2);
  s.cell->h_rate(0, 0) = -1.7e-3;
  s.cell->h_rate(1, 2) = 2.3e-4; // shearing on
  s.cell->stress = 1e5 * Mat3::Identity();
  s.cell->stress(1, 2) = s.cell->stress(2, 1) = -40.0;
  s.cell->dynamic_stress(0, 0) = 0.5;
  s.cell->stiffness = Vec3(1e8, 1.1e8, 0.9e8);
  save_specimen(s, file);
  const std::string bytes = bytes_of(file);
  EXPECT_EQ(bytes.substr(0, 8), "G0LABSP4");
  const Specimen loaded = load_specimen(file);
  ASSERT_TRUE(loaded.cell.has_value());
  EXPECT_EQ(loaded.cell->h, s.cell->h);
  EXPECT_EQ(loaded.cell->origin, s.cell->origin);
  EXPECT_EQ(loaded.cell->h_rate, s.cell->h_rate);
  EXPECT_EQ(loaded.cell->stress, s.cell->stress);
  EXPECT_EQ(loaded.cell->dynamic_stress, s.cell->dynamic_stress);
  EXPECT_EQ(loaded.cell->stiffness, s.cell->stiffness);
  EXPECT_EQ(loaded.clumps.position, s.clumps.position);
  EXPECT_FALSE(loaded.cell->shear_stress_control);
  save_specimen(loaded, file);
  EXPECT_EQ(bytes_of(file), bytes);

  // A cell whose shears are stress-controlled is version 5: version 4 and one byte more.
  s.cell->shear_stress_control = true;
  save_specimen(s, file);
  const std::string with_control = bytes_of(file);
  EXPECT_EQ(with_control.substr(0, 8), "G0LABSP5");
  EXPECT_EQ(with_control.size(), bytes.size() + 1);
  const Specimen controlled = load_specimen(file);
  EXPECT_TRUE(controlled.cell->shear_stress_control);
  EXPECT_EQ(controlled.cell->h, s.cell->h);
  EXPECT_EQ(controlled.clumps.position, s.clumps.position);
  save_specimen(controlled, file);
  EXPECT_EQ(bytes_of(file), with_control);
  fs::remove(file);
}

// A cell that no neighbour list could bin (non-finite, flat or left-handed) is refused, naming
// the file, like a non-finite clump; its checksum is intact, so only the check finds it.
TEST(SpecimenFile, ANonFiniteOrInvertedCellIsRefused) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_bad_cell";
  const Specimen good = test::periodic_specimen(40, 1.5, 3, 0.9, 0.2);
  const auto error_of = [&](const std::function<void(PeriodicCell&)>& spoil) {
    Specimen s = good;
    spoil(*s.cell);
    save_specimen(s, file);
    return load_error(file);
  };
  const std::string prefix = file.string() + ": the periodic cell";
  EXPECT_EQ(error_of([](PeriodicCell& c) { c.h(2, 1) = std::numeric_limits<double>::infinity(); }),
            prefix + " has a non-finite edge, origin, rate or measured stress");
  EXPECT_EQ(
      error_of([](PeriodicCell& c) { c.origin[0] = std::numeric_limits<double>::quiet_NaN(); }),
      prefix + " has a non-finite edge, origin, rate or measured stress");
  EXPECT_EQ(
      error_of([](PeriodicCell& c) { c.h_rate(0, 1) = std::numeric_limits<double>::quiet_NaN(); }),
      prefix + " has a non-finite edge, origin, rate or measured stress");
  EXPECT_EQ(
      error_of([](PeriodicCell& c) { c.stiffness[2] = std::numeric_limits<double>::infinity(); }),
      prefix + " has a non-finite edge, origin, rate or measured stress");
  // Two edges swapped: the same volume, left-handed.
  const std::string inverted = error_of([](PeriodicCell& c) { c.h.col(0).swap(c.h.col(1)); });
  EXPECT_TRUE(inverted.starts_with(prefix + "'s edge vectors have determinant -")) << inverted;
  const std::string flat = error_of([](PeriodicCell& c) { c.h.col(2) = c.h.col(0); });
  EXPECT_EQ(flat, prefix + "'s edge vectors have determinant 0 (a cell needs a positive volume, "
                           "right-handed)");
  fs::remove(file);
}

// A walled specimen is still written as version 3, byte for byte: a periodic one's file is the
// same bytes with magic 4 and the cell (h, origin, h_rate, then its measured stress, dynamic
// stress and stiffness, column by column: 42 doubles) after the walls, its checksum over all.
TEST(SpecimenFile, AWalledSpecimenKeepsVersionThreesBytes) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_walled";
  Specimen s = test::generated_specimen(40, 1.5, 3);
  save_specimen(s, file);
  const std::string walled = bytes_of(file);
  PeriodicCell cell;
  cell.h << 3e-3, 0.0, 1e-4, 0.0, 3.1e-3, 2e-4, 0.0, 0.0, 2.9e-3;
  cell.origin = Vec3(1e-4, -2e-4, 3e-4);
  cell.h_rate(2, 2) = -1e-3;
  cell.stress = 2e5 * Mat3::Identity();
  cell.stress(0, 1) = cell.stress(1, 0) = 1e3;
  cell.dynamic_stress(2, 2) = 3.0;
  cell.stiffness = Vec3(1e8, 2e8, 3e8);
  s.cell = cell;
  save_specimen(s, file);
  const std::string periodic = bytes_of(file);
  std::string cell_bytes;
  const auto append = [&](const auto& m) { // Eigen's storage: column by column
    cell_bytes.append(reinterpret_cast<const char*>(m.data()), m.size() * sizeof(double));
  };
  append(cell.h);
  append(cell.origin);
  append(cell.h_rate);
  append(cell.stress);
  append(cell.dynamic_stress);
  append(cell.stiffness);
  const std::size_t at = periodic.find(cell_bytes);
  ASSERT_NE(at, std::string::npos);
  std::string without = periodic;
  without.erase(at, cell_bytes.size());
  without[7] = '3';
  EXPECT_EQ(walled.substr(0, 8), "G0LABSP3");
  EXPECT_EQ(periodic.substr(0, 8), "G0LABSP4");
  // The same payload; each ends in the CRC-32 of its own.
  ASSERT_EQ(without.size(), walled.size());
  EXPECT_EQ(without.substr(0, without.size() - 4), walled.substr(0, walled.size() - 4));
  std::uint32_t stored = 0;
  std::memcpy(&stored, periodic.data() + periodic.size() - 4, 4);
  EXPECT_EQ(stored, crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(periodic.data()),
                          static_cast<uInt>(periodic.size() - 4)));
  fs::remove(file);
}

// Renumbered clumps (Specimen::reorder_clumps) keep their ids through a file: the ids block after
// the histories, which a specimen never renumbered does without (its bytes stay version 3's).
TEST(SpecimenFile, RenumberedClumpsKeepTheirIds) {
  const fs::path file = fs::temp_directory_path() / "g0lab_test_ids";
  Specimen s = test::generated_specimen(40, 1.5, 3);
  save_specimen(s, file);
  const std::string in_order = bytes_of(file);
  std::vector<int> order(s.clumps.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = static_cast<int>((7 * k + 3) % order.size()); // 7 and 40 are coprime
  s.reorder_clumps(order);
  save_specimen(s, file);
  const std::string renumbered = bytes_of(file);
  EXPECT_EQ(renumbered.size(), in_order.size() + 1 + 8 + 4 * order.size());
  const Specimen back = load_specimen(file);
  EXPECT_EQ(back.clumps.id, order);
  EXPECT_EQ(back.clumps.position, s.clumps.position);
  // An id twice, an id out of range, or bytes after the ids (the checksum made to match) are
  // refused.
  const std::string payload = renumbered.substr(0, renumbered.size() - 4);
  const std::size_t last_id = payload.size() - 4;
  const auto refused = [&](std::string bytes) {
    const std::uint32_t crc =
        crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()),
              static_cast<uInt>(bytes.size()));
    bytes.append(reinterpret_cast<const char*>(&crc), 4);
    write_bytes(file, bytes);
    return load_error(file).find("corrupt specimen file (clump ids)") != std::string::npos;
  };
  std::string twice = payload;
  std::memcpy(twice.data() + last_id, twice.data() + last_id - 4, 4);
  EXPECT_TRUE(refused(twice));
  std::string beyond = payload;
  const int too_large = static_cast<int>(order.size());
  std::memcpy(beyond.data() + last_id, &too_large, 4);
  EXPECT_TRUE(refused(beyond));
  EXPECT_TRUE(refused(payload + "x"));
  fs::remove(file);
}

} // namespace
} // namespace g0lab::io
