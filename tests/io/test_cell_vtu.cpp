// cell.vtu, drawn with specimen.vtu: a periodic cell as the one hexahedron ParaView reads, its
// corners where the neighbour list puts the cell's faces.
#include "g0lab/io/results.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <unistd.h>

namespace g0lab::io {
namespace {

namespace fs = std::filesystem;

// The text of the element `<tag ...>` that contains `marker`, between its opening and closing tag.
std::string element_text(const std::string& xml, const std::string& marker) {
  const std::size_t at = xml.find(marker);
  if (at == std::string::npos)
    return {};
  const std::size_t begin = xml.find('>', at) + 1;
  return xml.substr(begin, xml.find("</DataArray>", begin) - begin);
}

TEST(CellVtu, IsOneHexahedronWithTheCellsCorners) {
  PeriodicCell cell;
  cell.h << 3.1e-3, 0.2e-3, -0.4e-3, 0.0, 2.9e-3, 0.7e-3, 0.1e-3, 0.0, 3.3e-3; // triclinic
  cell.origin = Vec3(-1.2e-3, 0.5e-3, 2.0e-3);
  cell.h_rate(1, 2) = 1e-2; // not drawn
  const fs::path file = fs::temp_directory_path() / ("g0lab_cell_" + std::to_string(getpid()));
  write_cell_vtu(cell, file);
  std::ifstream in(file);
  const std::string xml{std::istreambuf_iterator<char>(in), {}};
  fs::remove(file);

  EXPECT_NE(xml.find("<Piece NumberOfPoints=\"8\" NumberOfCells=\"1\">"), std::string::npos) << xml;
  std::istringstream points(element_text(xml, "NumberOfComponents=\"3\""));
  // VTK's hexahedron: the face s2 = 0 counter-clockwise seen from the inside, then s2 = 1.
  const int corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                             {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const auto& s : corners) {
    Vec3 p;
    ASSERT_TRUE(points >> p[0] >> p[1] >> p[2]) << xml;
    const Vec3 expected = cell.origin + cell.h * Vec3(s[0], s[1], s[2]);
    EXPECT_LT((p - expected).norm(), 1e-8 * cell.h.norm()) << p.transpose();
  }
  double extra = 0.0;
  EXPECT_FALSE(points >> extra) << "more than 8 points";
  std::istringstream connectivity(element_text(xml, "Name=\"connectivity\""));
  for (int k = 0; k < 8; ++k) {
    int index = -1;
    ASSERT_TRUE(connectivity >> index);
    EXPECT_EQ(index, k);
  }
  EXPECT_EQ(std::stoi(element_text(xml, "Name=\"offsets\"")), 8);
  EXPECT_EQ(std::stoi(element_text(xml, "Name=\"types\"")), 12); // VTK_HEXAHEDRON
}

} // namespace
} // namespace g0lab::io
