#include "g0lab/io/results.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/atomic_file.hpp"

#include <array>
#include <fstream>
#include <limits>

#include <fmt/format.h>
#include <zlib.h>

namespace g0lab::io {

void write_history_csv(const std::vector<HistoryRow>& rows, const std::filesystem::path& path) {
  std::string out = "stage,step,time_s,sigma_x_kPa,sigma_y_kPa,sigma_z_kPa,void_ratio,"
                    "unbalanced_ratio,cn_sphere,time_step_s,steps_per_s\n";
  for (const auto& r : rows)
    out += fmt::format("{},{},{:.9g},{:.6g},{:.6g},{:.6g},{:.8g},{:.4g},{:.5g},{:.6g},{:.1f}\n",
                       r.stage, r.step, r.time, r.wall_stress[0] / 1e3, r.wall_stress[1] / 1e3,
                       r.wall_stress[2] / 1e3, r.void_ratio, r.unbalanced_ratio, r.cn_sphere,
                       r.time_step, r.steps_per_second);
  write_atomically(path, out);
}

void write_vtu(const Specimen& s, const std::filesystem::path& path) {
  const auto& sph = s.spheres;
  const std::size_t n = sph.size();
  std::string out;
  out += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n";
  out += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n<Points>\n", n, n);
  out += "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : sph.position)
    out += fmt::format("{:.9g} {:.9g} {:.9g}\n", p[0], p[1], p[2]);
  out += "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    out += fmt::format("{}\n", i);
  out += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    out += fmt::format("{}\n", i + 1);
  out += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    out += "1\n";
  out += "</DataArray>\n</Cells>\n<PointData Scalars=\"radius\">\n";
  out += "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (double r : sph.radius)
    out += fmt::format("{:.9g}\n", r);
  out += "</DataArray>\n<DataArray type=\"Int32\" Name=\"clump_id\" format=\"ascii\">\n";
  for (int c : sph.clump)
    out += fmt::format("{}\n", s.clumps.id[c]);
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"long_axis\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
  for (int c : sph.clump) {
    const Vec3 a = s.clumps.orientation[c] * Vec3::UnitX();
    out += fmt::format("{:.6f} {:.6f} {:.6f}\n", a[0], a[1], a[2]);
  }
  out += "</DataArray>\n<DataArray type=\"Float64\" Name=\"orientation_wxyz\" "
         "NumberOfComponents=\"4\" format=\"ascii\">\n";
  for (int c : sph.clump) {
    const Quat& q = s.clumps.orientation[c];
    out += fmt::format("{:.9f} {:.9f} {:.9f} {:.9f}\n", q.w(), q.x(), q.y(), q.z());
  }
  out += "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  write_atomically(path, out);
}

void write_cell_vtu(const PeriodicCell& cell, const std::filesystem::path& path) {
  // VTK_HEXAHEDRON's corner order: the face s2 = 0 counter-clockwise seen from the inside, then
  // the face s2 = 1.
  constexpr int hexahedron = 12;
  constexpr std::array<std::array<int, 3>, 8> corners = {
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
  std::string out;
  out += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n";
  out +=
      fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfCells=\"1\">\n<Points>\n", corners.size());
  out += "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& s : corners) {
    const Vec3 p = cell.origin + cell.h * Vec3(s[0], s[1], s[2]);
    out += fmt::format("{:.9g} {:.9g} {:.9g}\n", p[0], p[1], p[2]);
  }
  out += "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n0 1 2 3 4 5 6 7\n</DataArray>\n";
  out += fmt::format("<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n{}\n"
                     "</DataArray>\n",
                     corners.size());
  out += fmt::format("<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n{}\n"
                     "</DataArray>\n",
                     hexahedron);
  out += "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  write_atomically(path, out);
}

nlohmann::json to_json(const Mat3& m) {
  return {{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}};
}

nlohmann::json to_json(const LevelResult& fit) {
  return {{"G0_MPa", fit.g0 / 1e6},
          {"nu0", fit.nu0},
          {"G0_secant_MPa", fit.g0_secant / 1e6},
          {"nu0_secant", fit.nu0_secant}};
}

nlohmann::json to_json(const StateMeasures& m) {
  const auto cn = [](const CoordinationNumber& c) {
    return nlohmann::json{{"raw", c.raw},
                          {"mechanical", c.mechanical},
                          {"contacts", c.contacts},
                          {"N0", c.n0},
                          {"N1", c.n1}};
  };
  return {
      {"wall_stress_kPa", {m.wall_stress[0] / 1e3, m.wall_stress[1] / 1e3, m.wall_stress[2] / 1e3}},
      {"p_mean_kPa", m.mean_stress / 1e3},
      {"q_kPa", m.deviatoric_stress / 1e3},
      {"love_weber_stress_kPa", to_json(Mat3(m.love_weber / 1e3))},
      {"love_weber_p_kPa", m.love_weber.trace() / 3e3},
      {"e0", m.void_ratio},
      {"solid_fraction", m.solid_fraction},
      {"cn_particle", m.cn_particle.raw},
      {"cn_sphere", m.cn_sphere.raw},
      {"cn_particle_mech", m.cn_particle.mechanical},
      {"cn_sphere_mech", m.cn_sphere.mechanical},
      {"coordination_particle", cn(m.cn_particle)},
      {"coordination_sphere", cn(m.cn_sphere)},
      {"wall_contacts", m.wall_contacts},
      {"contact_normal_fabric", to_json(m.contact_normal_fabric)},
      {"contact_normal_anisotropy", deviatoric_intensity(m.contact_normal_fabric)},
      {"orientation_fabric", to_json(m.orientation_fabric)},
      {"orientation_anisotropy", deviatoric_intensity(m.orientation_fabric)}};
}

nlohmann::json to_json(const MobilisedFriction& m) {
  std::vector<double> edges;
  for (int k = 0; k <= MobilisedFriction::bins; ++k)
    edges.push_back(static_cast<double>(k) / MobilisedFriction::bins);
  nlohmann::json j = {{"definition", "m = |Ft| / (mu Fn) over the clump-clump contacts"},
                      {"contacts", m.contacts},
                      {"mean", m.mean},
                      {"bin_edges", edges},
                      {"histogram", m.histogram},
                      {"tolerances", MobilisedFriction::tolerances}};
  for (std::size_t k = 0; k < MobilisedFriction::tolerances.size(); ++k) {
    const std::string suffix = near_limit_suffix(k);
    j["near_limit_" + suffix] = m.fraction_near_limit[k];
    j["near_limit_kt_" + suffix] = m.stiffness_fraction_near_limit[k];
  }
  return j;
}

MobilisedFriction mobilised_friction_from_json(const nlohmann::json& j) {
  MobilisedFriction m;
  m.contacts = j.at("contacts").get<int>();
  m.mean = j.at("mean").get<double>();
  m.histogram = j.at("histogram").get<std::array<int, MobilisedFriction::bins>>();
  for (std::size_t k = 0; k < MobilisedFriction::tolerances.size(); ++k) {
    const std::string suffix = near_limit_suffix(k);
    m.fraction_near_limit[k] = j.at("near_limit_" + suffix).get<double>();
    m.stiffness_fraction_near_limit[k] = j.at("near_limit_kt_" + suffix).get<double>();
  }
  return m;
}

std::string near_limit_suffix(std::size_t k) {
  return fmt::format("{:g}pct", 100 * MobilisedFriction::tolerances[k]);
}

nlohmann::json to_json(const StageResult& st) {
  return {{"name", st.name},
          {"steps", st.steps},
          {"wall_time_s", st.wall_time},
          {"unbalanced_ratio", st.unbalanced_ratio},
          {"method", st.fire ? "fire" : "servo"}};
}

StageResult stage_result_from_json(const nlohmann::json& j) {
  return {j.at("name").get<std::string>(), j.at("steps").get<std::int64_t>(),
          j.at("wall_time_s").get<double>(), j.at("unbalanced_ratio").get<double>(),
          j.at("method").get<std::string>() == "fire"};
}

double number_or_nan(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = j.at(key);
  return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
}

void write_json(const nlohmann::json& j, const std::filesystem::path& path) {
  write_atomically(path, j.dump(2) + "\n");
}

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f)
    throw FileError(fmt::format("cannot read {}", path.string()));
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw FileError(fmt::format("{}: not valid JSON ({})", path.string(), e.what()));
  }
}

namespace {

std::uint32_t crc32_of(const std::string& text) {
  const uLong start = crc32(0L, Z_NULL, 0);
  return static_cast<std::uint32_t>(
      crc32(start, reinterpret_cast<const Bytef*>(text.data()), static_cast<uInt>(text.size())));
}

} // namespace

void write_checked_json(nlohmann::json j, const std::filesystem::path& path) {
  j.erase("crc32");
  j["crc32"] = crc32_of(j.dump());
  write_json(j, path);
}

nlohmann::json read_checked_json(const std::filesystem::path& path) {
  nlohmann::json j = read_json(path);
  if (!j.is_object() || !j.contains("crc32") || !j["crc32"].is_number_unsigned())
    throw FileError(fmt::format("{}: no checksum (\"crc32\")", path.string()));
  const auto stored = j["crc32"].get<std::uint32_t>();
  j.erase("crc32");
  if (crc32_of(j.dump()) != stored)
    throw FileError(
        fmt::format("{}: corrupted (its CRC-32 checksum does not match)", path.string()));
  return j;
}

std::string csv_field(const std::string& text) {
  std::string out = "\"";
  for (const char c : text)
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

} // namespace g0lab::io
