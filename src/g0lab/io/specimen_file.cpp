#include "g0lab/io/specimen_file.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/atomic_file.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>
#include <type_traits>

#include <fmt/format.h>
#include <zlib.h>

namespace g0lab::io {

namespace {

// Version 3 ends in zlib's CRC-32 of everything before it, so that a flipped bit (which in a
// coordinate would otherwise load as a valid, wrong specimen) is found. Version 4 is version 3
// with the periodic cell after the walls (its geometry and its measured stress and stiffness); only
// a periodic specimen is written as version 4, so that a walled one's file stays version 3's, byte
// for byte, and loads in a release that knows no cells. Version 5 is version 4 with one byte
// after the cell, whether its shears are stress-controlled; only such a cell is written as
// version 5, for the same reason. Versions 1 (no checksum) and 2 (a checksum
// of an earlier release's own hash, 8 bytes) still load, unverified. From version 3 on, the
// histories may be followed by the clumps' ids (a byte 1, then the ids; ClumpArrays::id), written
// only where they are not 0, 1, 2, ... in order (the clumps were renumbered), so that a specimen
// that never was keeps its bytes, and a release that reads no ids loads the rest.
constexpr std::uint8_t clump_ids_block = 1;
constexpr std::size_t magic_size = 8;
constexpr char magic_v1[magic_size] = {'G', '0', 'L', 'A', 'B', 'S', 'P', '1'};
constexpr char magic_v2[magic_size] = {'G', '0', 'L', 'A', 'B', 'S', 'P', '2'};
constexpr char magic_v3[magic_size] = {'G', '0', 'L', 'A', 'B', 'S', 'P', '3'};
constexpr char magic_v4[magic_size] = {'G', '0', 'L', 'A', 'B', 'S', 'P', '4'};
constexpr char magic_v5[magic_size] = {'G', '0', 'L', 'A', 'B', 'S', 'P', '5'};

std::uint32_t checksum(std::string_view bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes a uInt length: feed it in chunks below 4 GiB.
  for (std::size_t at = 0; at < bytes.size();) {
    const auto n = static_cast<uInt>(std::min<std::size_t>(bytes.size() - at, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + at), n);
    at += n;
  }
  return static_cast<std::uint32_t>(crc);
}

class Writer {
public:
  template <class T> void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T> void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    for (const auto& x : v)
      item(x);
  }
  void item(const Vec3& v) { pod(std::array<double, 3>{v[0], v[1], v[2]}); }
  void item(const Quat& q) { pod(std::array<double, 4>{q.w(), q.x(), q.y(), q.z()}); }
  // Column by column: a cell's edge vectors one after the other.
  void item(const Mat3& m) {
    for (int col = 0; col < 3; ++col)
      item(Vec3(m.col(col)));
  }
  template <class T> void item(const T& v) { pod(v); }
  // A wall byte for byte as the struct (the format reads it whole), its padding zeroed: left
  // uninitialised, it made two identical runs write different files.
  void item(const Wall& wall) {
    static_assert(sizeof(Wall) == 56, "a Wall field was added: write it here too");
    std::array<char, sizeof(Wall)> bytes{};
    const auto put = [&](std::size_t offset, const auto& field) {
      std::memcpy(bytes.data() + offset, &field, sizeof field);
    };
    put(offsetof(Wall, axis), wall.axis);
    put(offsetof(Wall, side), wall.side);
    put(offsetof(Wall, position), wall.position);
    put(offsetof(Wall, velocity), wall.velocity);
    put(offsetof(Wall, active), wall.active);
    put(offsetof(Wall, force), wall.force);
    put(offsetof(Wall, stiffness), wall.stiffness);
    put(offsetof(Wall, contacts), wall.contacts);
    out.append(bytes.data(), bytes.size());
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    out += s;
  }
  std::string out;
};

class Reader {
public:
  Reader(std::string data, std::string name) : in(std::move(data)), file(std::move(name)) {}
  template <class T> T pod() {
    if (at + sizeof(T) > in.size())
      throw FileError(fmt::format("{}: truncated specimen file", file));
    T v;
    std::memcpy(&v, in.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  template <class T> void vec(std::vector<T>& v) {
    const auto n = pod<std::uint64_t>();
    if (n > in.size())
      throw FileError(fmt::format("{}: corrupt specimen file", file));
    v.resize(n);
    for (auto& x : v)
      item(x);
  }
  void item(Vec3& v) {
    const auto a = pod<std::array<double, 3>>();
    v = Vec3(a[0], a[1], a[2]);
  }
  void item(Quat& q) {
    const auto a = pod<std::array<double, 4>>();
    q = Quat(a[0], a[1], a[2], a[3]);
  }
  void item(Mat3& m) {
    for (int col = 0; col < 3; ++col) {
      Vec3 v;
      item(v);
      m.col(col) = v;
    }
  }
  template <class T> void item(T& v) { v = pod<T>(); }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (at + n > in.size())
      throw FileError(fmt::format("{}: truncated specimen file", file));
    std::string s = in.substr(at, n);
    at += n;
    return s;
  }
  std::string in, file;
  std::size_t at = 0;
  int version = 0;
};

} // namespace

void save_specimen(const Specimen& s, const std::filesystem::path& path) {
  Writer w;
  const bool shear_control = s.cell && s.cell->shear_stress_control;
  w.out.append(shear_control ? magic_v5 : s.cell ? magic_v4 : magic_v3, magic_size);
  w.pod(s.material);
  w.pod<std::uint64_t>(s.templates.size());
  for (const auto& t : s.templates) {
    w.str(t.name);
    w.pod(t.aspect_ratio);
    w.vec(t.sphere_centres);
    w.vec(t.sphere_radii);
    w.pod(t.volume);
    w.item(t.inertia_per_density);
    w.pod(t.bounding_radius);
    w.pod(t.volume_relative_error);
  }
  const auto& c = s.clumps;
  w.vec(c.position);
  w.vec(c.orientation);
  w.vec(c.velocity);
  w.vec(c.angular_velocity);
  w.vec(c.force);
  w.vec(c.torque);
  w.vec(c.template_id);
  for (const Wall& wall : s.box.walls)
    w.item(wall);
  if (s.cell) {
    w.item(s.cell->h);
    w.item(s.cell->origin);
    w.item(s.cell->h_rate);
    // The measured state the next step's servo reads (as a wall's force and stiffness are).
    w.item(s.cell->stress);
    w.item(s.cell->dynamic_stress);
    w.item(s.cell->stiffness);
    if (shear_control)
      w.pod<std::uint8_t>(1);
  }
  w.item(s.gravity);
  w.pod(s.rotation_locked);
  w.pod(s.time);
  w.pod(s.step);
  w.vec(s.pair_history.pair);
  w.vec(s.pair_history.shear);
  w.vec(s.wall_history.pair);
  w.vec(s.wall_history.shear);
  if (!std::is_sorted(c.id.begin(), c.id.end())) { // ids are 0 .. n-1: sorted is in order
    w.pod(clump_ids_block);
    w.vec(c.id);
  }
  w.pod(checksum(w.out));
  write_atomically(path, w.out);
}

namespace {

// The file's bytes after its magic and its version, the checksum verified (versions 3 to 5) or
// dropped (version 2).
Reader open_specimen_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw FileError(fmt::format("cannot open specimen file {}", path.string()));
  Reader r(std::string(std::istreambuf_iterator<char>(f), {}), path.string());
  const auto starts_with = [&](const char* m) {
    return r.in.size() >= magic_size && std::memcmp(r.in.data(), m, magic_size) == 0;
  };
  if (starts_with(magic_v3) || starts_with(magic_v4) || starts_with(magic_v5)) {
    std::uint32_t stored = 0;
    if (r.in.size() >= magic_size + sizeof(stored))
      std::memcpy(&stored, r.in.data() + r.in.size() - sizeof(stored), sizeof(stored));
    r.in.resize(std::max(r.in.size(), magic_size + sizeof(stored)) - sizeof(stored));
    if (checksum(r.in) != stored)
      throw FileError(fmt::format("{}: the specimen file is corrupted (its CRC-32 checksum does "
                                  "not match); prepare the specimen again",
                                  path.string()));
  } else if (starts_with(magic_v2)) {
    r.in.resize(std::max(r.in.size(), magic_size + sizeof(std::uint64_t)) - sizeof(std::uint64_t));
  } else if (!starts_with(magic_v1)) {
    throw FileError(fmt::format("{} is not a g0lab specimen file", path.string()));
  }
  r.version = r.in[magic_size - 1] - '0';
  r.at = magic_size;
  return r;
}

void read_templates(Reader& r, Specimen& s) {
  s.templates.resize(r.pod<std::uint64_t>());
  for (auto& t : s.templates) {
    t.name = r.str();
    t.aspect_ratio = r.pod<double>();
    r.vec(t.sphere_centres);
    r.vec(t.sphere_radii);
    t.volume = r.pod<double>();
    r.item(t.inertia_per_density);
    t.bounding_radius = r.pod<double>();
    t.volume_relative_error = r.pod<double>();
  }
}

// The clump arrays, each checked (equal lengths, finite states, known templates), added to s.
void read_clumps(Reader& r, Specimen& s) {
  ClumpArrays saved;
  r.vec(saved.position);
  r.vec(saved.orientation);
  r.vec(saved.velocity);
  r.vec(saved.angular_velocity);
  r.vec(saved.force);
  r.vec(saved.torque);
  r.vec(saved.template_id);
  const std::size_t n = saved.position.size();
  for (const std::size_t size :
       {saved.orientation.size(), saved.velocity.size(), saved.angular_velocity.size(),
        saved.force.size(), saved.torque.size(), saved.template_id.size()})
    if (size != n)
      throw FileError(fmt::format("{}: corrupt specimen file ({} clump positions, but {} entries "
                                  "in another clump array)",
                                  r.file, n, size));
  for (std::size_t k = 0; k < n; ++k) {
    if (!saved.position[k].allFinite() || !saved.orientation[k].coeffs().allFinite() ||
        !saved.velocity[k].allFinite() || !saved.angular_velocity[k].allFinite())
      throw FileError(fmt::format("{}: clump {} has a non-finite position, orientation or velocity",
                                  r.file, k));
    if (saved.template_id[k] < 0 || saved.template_id[k] >= static_cast<int>(s.templates.size()))
      throw FileError(fmt::format("{}: corrupt specimen file (template id)", r.file));
    s.add_clump(saved.template_id[k], saved.position[k], saved.orientation[k]);
  }
  // add_clump normalises the quaternion; keep the stored bits.
  s.clumps.orientation = saved.orientation;
  s.clumps.velocity = saved.velocity;
  s.clumps.angular_velocity = saved.angular_velocity;
  s.clumps.force = saved.force;
  s.clumps.torque = saved.torque;
}

// The periodic cell of a version 4 or 5 file: finite, and a right-handed parallelepiped of positive
// volume (the neighbour list's reduced coordinates invert h).
PeriodicCell read_cell(Reader& r) {
  PeriodicCell cell;
  r.item(cell.h);
  r.item(cell.origin);
  r.item(cell.h_rate);
  r.item(cell.stress);
  r.item(cell.dynamic_stress);
  r.item(cell.stiffness);
  if (!cell.h.allFinite() || !cell.origin.allFinite() || !cell.h_rate.allFinite() ||
      !cell.stress.allFinite() || !cell.dynamic_stress.allFinite() || !cell.stiffness.allFinite())
    throw FileError(fmt::format(
        "{}: the periodic cell has a non-finite edge, origin, rate or measured stress", r.file));
  if (const double det = cell.h.determinant(); det <= 0.0)
    throw FileError(fmt::format("{}: the periodic cell's edge vectors have determinant {:g} (a "
                                "cell needs a positive volume, right-handed)",
                                r.file, det));
  return cell;
}

// The contact histories, each pair's indices in range.
void read_histories(Reader& r, Specimen& s) {
  r.vec(s.pair_history.pair);
  r.vec(s.pair_history.shear);
  r.vec(s.wall_history.pair);
  r.vec(s.wall_history.shear);
  const int spheres = static_cast<int>(s.spheres.size());
  for (const auto& [i, j] : s.pair_history.pair)
    if (i < 0 || j >= spheres || i >= j)
      throw FileError(fmt::format("{}: corrupt specimen file (contact history)", r.file));
  for (const auto& [i, w] : s.wall_history.pair)
    if (i < 0 || i >= spheres || w < 0 || w >= 6)
      throw FileError(fmt::format("{}: corrupt specimen file (wall history)", r.file));
  if (s.pair_history.pair.size() != s.pair_history.shear.size() ||
      s.wall_history.pair.size() != s.wall_history.shear.size())
    throw FileError(fmt::format("{}: corrupt specimen file (history counts)", r.file));
}

// The clump ids block after the histories: its tag, then a permutation of 0 .. n-1, the file's end.
void read_clump_ids(Reader& r, Specimen& s) {
  if (r.pod<std::uint8_t>() != clump_ids_block)
    throw FileError(fmt::format("{}: corrupt specimen file (bytes after the histories)", r.file));
  std::vector<int> ids;
  r.vec(ids);
  std::vector<std::uint8_t> seen(s.clumps.size(), 0);
  if (ids.size() != s.clumps.size() || r.at != r.in.size())
    throw FileError(fmt::format("{}: corrupt specimen file (clump ids)", r.file));
  for (int id : ids) {
    if (id < 0 || id >= static_cast<int>(ids.size()) || seen[id])
      throw FileError(fmt::format("{}: corrupt specimen file (clump ids)", r.file));
    seen[id] = 1;
  }
  s.clumps.id = std::move(ids);
}

} // namespace

Specimen load_specimen(const std::filesystem::path& path) {
  Reader r = open_specimen_file(path);
  Specimen s;
  s.material = r.pod<Material>();
  read_templates(r, s);
  read_clumps(r, s);
  for (Wall& wall : s.box.walls)
    wall = r.pod<Wall>();
  if (r.version >= 4) {
    s.cell = read_cell(r);
    if (r.version == 5 && r.pod<std::uint8_t>() != 1)
      throw FileError(fmt::format("{}: corrupt specimen file (cell shear control)", r.file));
    s.cell->shear_stress_control = r.version == 5;
  }
  r.item(s.gravity);
  s.rotation_locked = r.pod<bool>();
  s.time = r.pod<double>();
  s.step = r.pod<std::int64_t>();
  read_histories(r, s);
  if (r.version >= 3 && r.at < r.in.size())
    read_clump_ids(r, s);
  s.update_sphere_positions();
  return s;
}

} // namespace g0lab::io
