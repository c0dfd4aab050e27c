#include "g0lab/shape/clump_template.hpp"

#include "g0lab/core/error.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <utility>

namespace g0lab::shape {
namespace {

constexpr double ar_tolerance = 1e-9;

struct ProtocolShape {
  double aspect_ratio;
  int n_spheres;
};
constexpr std::array<ProtocolShape, 6> protocol_shapes{
    {{1.0, 1}, {1.25, 5}, {1.5, 6}, {1.75, 7}, {2.0, 9}, {2.5, 13}}};

std::string format_number(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

// Two decimals as in the protocol ("1.50"), more only where two would make distinct shapes share
// a name.
std::string format_aspect_ratio(double aspect_ratio) {
  std::string text = format_number("%.2f", aspect_ratio);
  if (std::abs(std::strtod(text.c_str(), nullptr) - aspect_ratio) > ar_tolerance)
    text = format_number("%.8g", aspect_ratio);
  return text;
}

// Integrals of 1, x and x x^T over a solid, x measured from a fixed reference point.
struct RawMoments {
  double volume = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
};

struct MassProperties {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero(); // relative to the reference point of the raw moments
  Mat3 inertia = Mat3::Zero();  // per unit density, about the centroid
};

MassProperties mass_properties(const RawMoments& m) {
  MassProperties p;
  p.volume = m.volume;
  p.centroid = m.first / m.volume;
  const Mat3 central = m.second - m.volume * p.centroid * p.centroid.transpose();
  p.inertia = central.trace() * Mat3::Identity() - central;
  return p;
}

// One lattice rule for the union of spheres (centres relative to the reference point): lattice
// points with spacing h cover the projection of the union on the plane normal to `axis`, offset by
// shift * h. Along `axis` each column's chord (the merged sphere intervals) is integrated exactly,
// so the only error is that of the 2D lattice, which is unbiased over uniformly random shifts.
RawMoments integrate_lattice(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                             const Vec3& lo, const Vec3& hi, int axis, double h,
                             const Eigen::Vector2d& shift) {
  const int a = (axis + 1) % 3;
  const int b = (axis + 2) % 3;
  double v = 0, su = 0, sa = 0, sb = 0, suu = 0, saa = 0, sbb = 0, sua = 0, sub = 0, sab = 0;
  std::vector<int> row;
  std::vector<std::pair<double, double>> chords;
  for (int j = 0;; ++j) {
    const double pa = lo[a] + (j + shift[0]) * h;
    if (pa >= hi[a])
      break;
    // Per-row culling: only spheres whose slab contains this row can be cut by its columns.
    row.clear();
    for (std::size_t i = 0; i < centres.size(); ++i)
      if (std::abs(pa - centres[i][a]) < radii[i])
        row.push_back(static_cast<int>(i));
    if (row.empty())
      continue;
    for (int k = 0;; ++k) {
      const double pb = lo[b] + (k + shift[1]) * h;
      if (pb >= hi[b])
        break;
      chords.clear();
      for (int i : row) {
        const double da = pa - centres[i][a];
        const double db = pb - centres[i][b];
        const double q = radii[i] * radii[i] - da * da - db * db;
        if (q <= 0)
          continue;
        const double half = std::sqrt(q);
        chords.emplace_back(centres[i][axis] - half, centres[i][axis] + half);
      }
      if (chords.empty())
        continue;
      std::sort(chords.begin(), chords.end());
      double length = 0, m1 = 0, m2 = 0;
      const auto add = [&](double u0, double u1) {
        length += u1 - u0;
        m1 += (u1 * u1 - u0 * u0) / 2;
        m2 += (u1 * u1 * u1 - u0 * u0 * u0) / 3;
      };
      auto [start, end] = chords.front();
      for (const auto& [u0, u1] : chords) {
        if (u0 > end) {
          add(start, end);
          start = u0;
        }
        end = std::max(end, u1);
      }
      add(start, end);
      v += length;
      su += m1;
      sa += pa * length;
      sb += pb * length;
      suu += m2;
      saa += pa * pa * length;
      sbb += pb * pb * length;
      sua += pa * m1;
      sub += pb * m1;
      sab += pa * pb * length;
    }
  }
  const double cell = h * h;
  RawMoments m;
  m.volume = v * cell;
  m.first[axis] = su * cell;
  m.first[a] = sa * cell;
  m.first[b] = sb * cell;
  m.second(axis, axis) = suu * cell;
  m.second(a, a) = saa * cell;
  m.second(b, b) = sbb * cell;
  m.second(axis, a) = m.second(a, axis) = sua * cell;
  m.second(axis, b) = m.second(b, axis) = sub * cell;
  m.second(a, b) = m.second(b, a) = sab * cell;
  return m;
}

// Volume and principal moments (ascending), the quantities whose error is stated.
std::array<double, 4> checked_quantities(const MassProperties& p) {
  const Vec3 moments =
      Eigen::SelfAdjointEigenSolver<Mat3>(p.inertia, Eigen::EigenvaluesOnly).eigenvalues();
  return {p.volume, moments[0], moments[1], moments[2]};
}

void validate_spheres(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                      double target_volume, int resolution) {
  const std::string key = "specimen.template";
  if (centres.empty())
    throw InputError(key, "needs at least one sphere");
  if (centres.size() != radii.size())
    throw InputError(key, std::to_string(centres.size()) + " sphere centres but " +
                              std::to_string(radii.size()) + " radii");
  for (std::size_t i = 0; i < centres.size(); ++i) {
    if (!centres[i].allFinite())
      throw InputError(key, "sphere " + std::to_string(i) + " has a non-finite centre");
    if (!(radii[i] > 0) || !std::isfinite(radii[i]))
      throw InputError(key, "sphere " + std::to_string(i) + " has radius " +
                                format_number("%g", radii[i]) + "; radii must be positive");
  }
  if (!(target_volume >= 0) || !std::isfinite(target_volume))
    throw InputError(key, "target volume must be positive (or 0 to keep the given size), got " +
                              format_number("%g", target_volume));
  if (resolution < 8)
    throw InputError(key, "integration resolution must be at least 8, got " +
                              std::to_string(resolution));
}

} // namespace

ClumpTemplate collinear_template(double aspect_ratio, int n_spheres, double equivalent_radius) {
  const std::string key = "specimen.aspect_ratio";
  if (!(aspect_ratio >= 1) || !std::isfinite(aspect_ratio))
    throw InputError(key, "must be at least 1, got " + format_number("%g", aspect_ratio));
  if (n_spheres < 1)
    throw InputError(key, "needs at least 1 subsphere, got " + std::to_string(n_spheres));
  if (n_spheres == 1 && std::abs(aspect_ratio - 1) > ar_tolerance)
    throw InputError(key, "a single subsphere gives AR 1, got AR " +
                              format_number("%g", aspect_ratio) + "; use more subspheres");
  if (!(equivalent_radius > 0) || !std::isfinite(equivalent_radius))
    throw InputError("specimen.equivalent_radius",
                     "must be positive, got " + format_number("%g", equivalent_radius));
  // Spacing in units of the subsphere radius.
  const double spacing = n_spheres > 1 ? 2 * (aspect_ratio - 1) / (n_spheres - 1) : 0.0;
  if (spacing >= 2)
    throw InputError(
        key, "AR " + format_number("%g", aspect_ratio) + " with " + std::to_string(n_spheres) +
                 " subspheres leaves them not overlapping (spacing >= 2r); use at least " +
                 std::to_string(static_cast<int>(std::floor(aspect_ratio)) + 1) + " subspheres");

  std::vector<double> x(n_spheres);
  for (int i = 0; i < n_spheres; ++i)
    x[i] = (i - 0.5 * (n_spheres - 1)) * spacing;

  // Solid of revolution, unit subsphere radius. Equal spheres: the nearest centre gives the
  // profile, so between midpoints of neighbouring centres the profile is one sphere's and the
  // integrands (rho^2, rho^4, rho^2 x^2) are polynomials of degree <= 4 in x, which 3-point
  // Gauss-Legendre integrates exactly.
  const std::array<double, 3> nodes{-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const std::array<double, 3> weights{5.0 / 9, 8.0 / 9, 5.0 / 9};
  double volume = 0, axial = 0, transverse = 0;
  for (int i = 0; i < n_spheres; ++i) {
    const double x0 = i == 0 ? x[i] - 1 : x[i] - spacing / 2;
    const double x1 = i == n_spheres - 1 ? x[i] + 1 : x[i] + spacing / 2;
    const double mid = (x0 + x1) / 2;
    const double half = (x1 - x0) / 2;
    for (int k = 0; k < 3; ++k) {
      const double xs = mid + half * nodes[k];
      const double rho2 = 1 - (xs - x[i]) * (xs - x[i]);
      const double w = half * weights[k];
      volume += w * pi * rho2;
      axial += w * pi / 2 * rho2 * rho2;
      transverse += w * pi * (rho2 * rho2 / 4 + rho2 * xs * xs);
    }
  }

  const double r = equivalent_radius * std::cbrt(4.0 / 3 * pi / volume);
  ClumpTemplate t;
  t.name = "AR" + format_aspect_ratio(aspect_ratio) + "-n" + std::to_string(n_spheres);
  t.aspect_ratio = aspect_ratio;
  for (double xi : x)
    t.sphere_centres.emplace_back(xi * r, 0.0, 0.0);
  t.sphere_radii.assign(n_spheres, r);
  t.volume = volume * r * r * r;
  const double r5 = std::pow(r, 5);
  t.inertia_per_density = Vec3(axial * r5, transverse * r5, transverse * r5);
  t.bounding_radius = (std::abs(x.front()) + 1) * r;
  return t;
}

ClumpTemplate protocol_template(double aspect_ratio, double equivalent_radius) {
  std::string allowed;
  for (const auto& shape : protocol_shapes) {
    if (std::abs(aspect_ratio - shape.aspect_ratio) <= ar_tolerance) {
      ClumpTemplate t = collinear_template(shape.aspect_ratio, shape.n_spheres, equivalent_radius);
      t.name = "AR" + format_number("%.2f", shape.aspect_ratio);
      return t;
    }
    allowed += (allowed.empty() ? "" : ", ") + format_number("%.2f", shape.aspect_ratio);
  }
  throw InputError("specimen.aspect_ratio",
                   format_number("%g", aspect_ratio) +
                       " is not a protocol shape (allowed: " + allowed +
                       "); other shapes need `specimen.subspheres` (number of subspheres) or a "
                       "user sphere list");
}

ClumpTemplate union_template(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                             double target_volume, int resolution) {
  validate_spheres(centres, radii, target_volume, resolution);

  // Integrate about the bounding-box centre so the second moments lose little to cancellation.
  Vec3 lo = centres[0].array() - radii[0];
  Vec3 hi = centres[0].array() + radii[0];
  for (std::size_t i = 1; i < centres.size(); ++i) {
    lo = lo.cwiseMin((centres[i].array() - radii[i]).matrix());
    hi = hi.cwiseMax((centres[i].array() + radii[i]).matrix());
  }
  const Vec3 reference = (lo + hi) / 2;
  std::vector<Vec3> local(centres.size());
  for (std::size_t i = 0; i < centres.size(); ++i)
    local[i] = centres[i] - reference;
  lo -= reference;
  hi -= reference;

  // Columns along the longest box edge: the fewest lattice points for a given spacing.
  int axis = 0;
  const Vec3 extent = hi - lo;
  extent.maxCoeff(&axis);
  const double h =
      std::max(extent[(axis + 1) % 3], extent[(axis + 2) % 3]) / static_cast<double>(resolution);

  // Randomised quasi-Monte Carlo: average lattice rules over shifts from the R2 sequence
  // (deterministic) and state 3 standard errors of the shifted estimates. Averaging the raw
  // moments keeps the mean unbiased. 8 shifts sometimes agreed by chance and understated the
  // error; with 16, on 3000 random orientations of the protocol chains, the true error of volume
  // and moments (~2e-5) stayed below the stated one (~2e-4).
  constexpr int shifts = 16;
  const double plastic = 1.32471795724474602596;
  RawMoments sum;
  std::array<std::array<double, 4>, shifts> estimates;
  for (int k = 0; k < shifts; ++k) {
    const Eigen::Vector2d shift(std::fmod(0.5 + k / plastic, 1.0),
                                std::fmod(0.5 + k / (plastic * plastic), 1.0));
    const RawMoments m = integrate_lattice(local, radii, lo, hi, axis, h, shift);
    sum.volume += m.volume;
    sum.first += m.first;
    sum.second += m.second;
    estimates[k] = checked_quantities(mass_properties(m));
  }
  sum.volume /= shifts;
  sum.first /= shifts;
  sum.second /= shifts;
  const MassProperties props = mass_properties(sum);
  const std::array<double, 4> mean = checked_quantities(props);
  double relative_error = 0;
  for (int q = 0; q < 4; ++q) {
    double variance = 0;
    for (const auto& e : estimates)
      variance += (e[q] - mean[q]) * (e[q] - mean[q]);
    variance /= shifts - 1;
    relative_error = std::max(relative_error, 3 * std::sqrt(variance / shifts) / mean[q]);
  }

  // Eigenvalues ascend, so column 0 (smallest moment: the long axis) becomes body x.
  const Eigen::SelfAdjointEigenSolver<Mat3> solver(props.inertia);
  Mat3 axes = solver.eigenvectors();
  if (axes.determinant() < 0)
    axes.col(2) = -axes.col(2);

  const double scale = target_volume > 0 ? std::cbrt(target_volume / props.volume) : 1.0;
  ClumpTemplate t;
  t.name = "user";
  t.volume = props.volume * scale * scale * scale;
  t.inertia_per_density = solver.eigenvalues() * std::pow(scale, 5);
  t.volume_relative_error = relative_error;
  Vec3 body_lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 body_hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Vec3 c = scale * (axes.transpose() * (local[i] - props.centroid));
    const double r = scale * radii[i];
    t.sphere_centres.push_back(c);
    t.sphere_radii.push_back(r);
    t.bounding_radius = std::max(t.bounding_radius, c.norm() + r);
    body_lo = body_lo.cwiseMin((c.array() - r).matrix());
    body_hi = body_hi.cwiseMax((c.array() + r).matrix());
  }
  const Vec3 body_extent = body_hi - body_lo;
  t.aspect_ratio = body_extent.maxCoeff() / body_extent.minCoeff();
  return t;
}

} // namespace g0lab::shape
