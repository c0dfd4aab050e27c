#include "g0lab/protocol/generation.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/state/cell_order.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include <fmt/format.h>

namespace g0lab {

namespace {

// Uniformly random rotation (Shoemake's method).
Quat random_rotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2.0 * pi * u(rng), u3 = 2.0 * pi * u(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3));
}

// Long axis (body x) at `angle` from +x in the x-z plane, random spin about it.
Quat deposition_rotation(double angle, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> spin(0.0, 2.0 * pi);
  return Quat(Eigen::AngleAxisd(-angle, Vec3::UnitY())) *
         Quat(Eigen::AngleAxisd(spin(rng), Vec3::UnitX()));
}

// Hash grid of placed subspheres for the overlap test of random sequential addition. With a
// periodic side L (> 0) the grid wraps: points are stored wrapped into [0, L)^3, the grid has a
// whole number of bins per side (at least 3, each at least `cell` wide) and distances are to the
// nearest image.
class PlacementGrid {
public:
  explicit PlacementGrid(double cell, double periodic_side = 0.0)
      : side_(periodic_side),
        bins_(side_ > 0.0 ? std::max(3L, static_cast<long>(side_ / cell)) : 0),
        cell_(side_ > 0.0 ? side_ / bins_ : cell) {}
  bool overlaps(const Vec3& point, double r) const {
    const Vec3 p = wrap(point);
    const auto c = key(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end())
            continue;
          for (const auto& [q, rq] : it->second)
            if (nearest(q - p).squaredNorm() < (r + rq) * (r + rq))
              return true;
        }
    return false;
  }
  void insert(const Vec3& point, double r) {
    const Vec3 p = wrap(point);
    const auto c = key(p);
    cells_[pack(c[0], c[1], c[2])].emplace_back(p, r);
  }

private:
  Vec3 wrap(const Vec3& p) const {
    if (side_ <= 0.0)
      return p;
    Vec3 w;
    for (int a = 0; a < 3; ++a)
      w[a] = p[a] - side_ * std::floor(p[a] / side_);
    return w;
  }
  Vec3 nearest(const Vec3& d) const {
    if (side_ <= 0.0)
      return d;
    Vec3 n;
    for (int a = 0; a < 3; ++a)
      n[a] = d[a] - side_ * std::round(d[a] / side_);
    return n;
  }
  std::array<long, 3> key(const Vec3& p) const {
    return {static_cast<long>(std::floor(p[0] / cell_)),
            static_cast<long>(std::floor(p[1] / cell_)),
            static_cast<long>(std::floor(p[2] / cell_))};
  }
  long pack(long x, long y, long z) const {
    if (bins_ > 0) { // the bins wrap with the cell
      x = (x % bins_ + bins_) % bins_;
      y = (y % bins_ + bins_) % bins_;
      z = (z % bins_ + bins_) % bins_;
    }
    return (x * 73856093L) ^ (y * 19349663L) ^ (z * 83492791L);
  }
  double side_;
  long bins_;
  double cell_;
  std::unordered_map<long, std::vector<std::pair<Vec3, double>>> cells_;
};

// Random sequential addition of settings.particles clumps of template 0 in [lower, upper]: every
// subsphere inside it, or (periodic_side > 0) centres anywhere in it and the overlap test across
// its faces; stored sorted by bins of the clump's size.
void add_random_clumps(Specimen& specimen, const GenerationSettings& settings, const Vec3& lower,
                       const Vec3& upper, double periodic_side) {
  const bool periodic = periodic_side > 0.0;
  const auto& t = specimen.templates.at(0);
  const double max_r = *std::max_element(t.sphere_radii.begin(), t.sphere_radii.end());
  std::mt19937_64 rng(settings.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PlacementGrid grid(2.0 * max_r, periodic_side);
  std::vector<Vec3> positions;
  std::vector<Quat> orientations;
  positions.reserve(settings.particles);
  for (int k = 0; k < settings.particles; ++k) {
    bool placed = false;
    for (int attempt = 0; attempt < settings.attempts_per_clump && !placed; ++attempt) {
      const Quat q = settings.deposition_angle
                         ? deposition_rotation(*settings.deposition_angle, rng)
                         : random_rotation(rng);
      const Mat3 rot = q.toRotationMatrix();
      // Keep every subsphere inside the region: no wall contacts at the start (a periodic cell
      // has no walls: its centres fill it).
      Vec3 lo = Vec3::Constant(periodic ? 0.0 : 1e300),
           hi = Vec3::Constant(periodic ? 0.0 : -1e300);
      for (std::size_t s = 0; s < t.sphere_radii.size() && !periodic; ++s) {
        const Vec3 c = rot * t.sphere_centres[s];
        lo = lo.cwiseMin(c - Vec3::Constant(t.sphere_radii[s]));
        hi = hi.cwiseMax(c + Vec3::Constant(t.sphere_radii[s]));
      }
      Vec3 x;
      bool fits = true;
      for (int a = 0; a < 3; ++a) {
        const double from = lower[a] - lo[a], to = upper[a] - hi[a];
        if (to <= from)
          fits = false;
        x[a] = from + (to - from) * u(rng);
      }
      if (!fits)
        break;
      bool clear = true;
      for (std::size_t s = 0; s < t.sphere_radii.size() && clear; ++s)
        clear = !grid.overlaps(x + rot * t.sphere_centres[s], t.sphere_radii[s]);
      if (!clear)
        continue;
      for (std::size_t s = 0; s < t.sphere_radii.size(); ++s)
        grid.insert(x + rot * t.sphere_centres[s], t.sphere_radii[s]);
      positions.push_back(x);
      orientations.push_back(q);
      placed = true;
    }
    if (!placed)
      throw RunError(fmt::format(
          "specimen: could not place clump {} of {} without overlap after {} random attempts "
          "(solid fraction {:.3f} reached); lower specimen.initial_solid_fraction or the number "
          "of particles",
          k + 1, settings.particles, settings.attempts_per_clump,
          k * t.volume / (upper - lower).prod()));
  }
  // Stored in cell order, so that neighbours sit close in memory.
  for (int k : cell_order(positions, lower, 2.0 * t.bounding_radius))
    specimen.add_clump(0, positions[k], orientations[k]);
}

} // namespace

void place_clumps(Specimen& specimen, const GenerationSettings& settings, const Vec3& lower,
                  const Vec3& upper) {
  add_random_clumps(specimen, settings, lower, upper, 0.0);
}

void generate_specimen(Specimen& specimen, const GenerationSettings& settings) {
  if (settings.initial_solid_fraction <= 0.0 || settings.initial_solid_fraction >= 0.5)
    throw InputError("specimen.initial_solid_fraction",
                     fmt::format("must be in (0, 0.5) for random placement, got {}",
                                 settings.initial_solid_fraction));
  const double side = std::cbrt(settings.particles * specimen.templates.at(0).volume /
                                settings.initial_solid_fraction);
  specimen.box = WallBox::cube(Vec3::Zero(), Vec3::Constant(side));
  if (!settings.periodic) {
    place_clumps(specimen, settings, Vec3::Zero(), Vec3::Constant(side));
    return;
  }
  // The cell must hold the neighbour search's bins across its faces (NeighborList): a few clump
  // sizes per side.
  const double size = 2.0 * specimen.templates.at(0).bounding_radius;
  if (side < 3.0 * size)
    throw InputError("specimen.particles",
                     fmt::format("{} clumps make a periodic cell of {:.3g} clump lengths per side; "
                                 "it needs at least 3 (use more particles)",
                                 settings.particles, side / size));
  for (Wall& wall : specimen.box.walls)
    wall.active = false;
  PeriodicCell cell;
  cell.h = side * Mat3::Identity();
  cell.shear_stress_control = settings.shear_stress_control;
  specimen.cell = cell;
  add_random_clumps(specimen, settings, Vec3::Zero(), Vec3::Constant(side), side);
}

} // namespace g0lab
