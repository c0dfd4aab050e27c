#include "g0lab/shape/clump_template.hpp"

#include "g0lab/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

namespace g0lab::shape {
namespace {

constexpr double r_eq = 1e-3;

double sphere_volume(double r) {
  return 4.0 / 3 * pi * r * r * r;
}

void expect_input_error(const std::function<void()>& call, const std::string& key) {
  try {
    call();
    ADD_FAILURE() << "no InputError thrown, expected key " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
  }
}

Vec3 rotated(const Vec3& v) {
  static const Quat q = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, -0.5).normalized())).normalized();
  return q * v;
}

// DESIGN.md section 1, the printed check values.
struct CheckValue {
  double aspect_ratio, r_mm, axial, transverse;
};

TEST(CollinearTemplate, MatchesDesignCheckValues) {
  const CheckValue values[] = {{1.25, 0.8994, 0.3455, 0.4422},
                               {1.5, 0.8302, 0.3047, 0.5023},
                               {1.75, 0.7785, 0.2736, 0.5758},
                               {2.0, 0.7376, 0.2493, 0.6589},
                               {2.5, 0.6759, 0.2135, 0.8480}};
  for (const auto& v : values) {
    SCOPED_TRACE(v.aspect_ratio);
    const ClumpTemplate t = protocol_template(v.aspect_ratio, r_eq);
    const double m_r2 = t.mass(1.0) * r_eq * r_eq;
    EXPECT_NEAR(t.sphere_radii[0] / 1e-3, v.r_mm, 6e-5);
    EXPECT_NEAR(t.inertia(1.0)[0] / m_r2, v.axial, 6e-5);
    EXPECT_NEAR(t.inertia(1.0)[1] / m_r2, v.transverse, 6e-5);
    EXPECT_DOUBLE_EQ(t.inertia_per_density[1], t.inertia_per_density[2]);
    EXPECT_DOUBLE_EQ(t.volume_relative_error, 0.0);
  }
}

TEST(CollinearTemplate, UnionVolumeMatchesClosedForm) {
  for (const double ar : {1.0, 1.25, 1.5, 1.75, 2.0, 2.5}) {
    SCOPED_TRACE(ar);
    const ClumpTemplate t = protocol_template(ar, r_eq);
    const std::size_t n = t.sphere_radii.size();
    const double r = t.sphere_radii[0];
    const double s = n > 1 ? (t.sphere_centres[1] - t.sphere_centres[0]).norm() : 0.0;
    // V = (4/3) pi r^3 + (n-1) pi (r^2 s - s^3/12), from DESIGN.md.
    const double formula = sphere_volume(r) + (n - 1) * pi * (r * r * s - s * s * s / 12);
    EXPECT_NEAR(formula / sphere_volume(r_eq), 1.0, 1e-12);
    EXPECT_NEAR(t.volume / sphere_volume(r_eq), 1.0, 1e-12);
    EXPECT_NEAR((2 * r + (n - 1) * s) / (2 * r), ar, 1e-12);
    EXPECT_NEAR(t.bounding_radius, ar * r, 1e-15);
    // Centroid at the origin, chain on body x.
    Vec3 mean = Vec3::Zero();
    for (const Vec3& c : t.sphere_centres) {
      mean += c / n;
      EXPECT_EQ(c.y(), 0.0);
      EXPECT_EQ(c.z(), 0.0);
    }
    EXPECT_LT(mean.norm(), 1e-15);
  }
}

TEST(CollinearTemplate, ProtocolNamesAndSubsphereCounts) {
  EXPECT_EQ(protocol_template(1.5).name, "AR1.50");
  EXPECT_EQ(protocol_template(1.0).sphere_radii.size(), 1u);
  EXPECT_EQ(protocol_template(2.5 + 5e-10).sphere_radii.size(), 13u);
  EXPECT_EQ(collinear_template(1.5, 8, r_eq).name, "AR1.50-n8");
}

TEST(CollinearTemplate, SingleSphereHasSolidSphereInertia) {
  const ClumpTemplate t = collinear_template(1.0, 1, 2e-3);
  EXPECT_NEAR(t.sphere_radii[0], 2e-3, 1e-18);
  const double m = t.mass(2500);
  EXPECT_NEAR(m, 2500 * sphere_volume(2e-3), 1e-12 * m);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(t.inertia(2500)[k], 0.4 * m * 4e-6, 1e-12 * m * 4e-6);
}

TEST(UnionTemplate, SingleSphere) {
  const double r = 0.7;
  const ClumpTemplate t = union_template({Vec3(3, -2, 1)}, {r});
  EXPECT_LT(t.volume_relative_error, 1e-3);
  EXPECT_GT(t.volume_relative_error, 0.0);
  EXPECT_NEAR(t.volume / sphere_volume(r), 1.0, t.volume_relative_error);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(t.inertia_per_density[k] / (0.4 * sphere_volume(r) * r * r), 1.0,
                t.volume_relative_error);
  EXPECT_LT(t.sphere_centres[0].norm(), 1e-3 * r);
  EXPECT_NEAR(t.aspect_ratio, 1.0, 1e-3);
}

TEST(UnionTemplate, TwoDisjointSpheresFollowParallelAxisTheorem) {
  const double r1 = 1.0, r2 = 0.5, distance = 3.0;
  const Vec3 axis = rotated(Vec3::UnitX());
  const Vec3 c1(1, 2, 3);
  const ClumpTemplate t = union_template({c1, c1 + distance * axis}, {r1, r2});

  const double m1 = sphere_volume(r1), m2 = sphere_volume(r2);
  const double d1 = m2 * distance / (m1 + m2), d2 = m1 * distance / (m1 + m2);
  const double own = 0.4 * (m1 * r1 * r1 + m2 * r2 * r2);
  const Vec3 expected(own, own + m1 * d1 * d1 + m2 * d2 * d2, own + m1 * d1 * d1 + m2 * d2 * d2);
  const double tol = t.volume_relative_error;
  EXPECT_LT(tol, 1e-3);
  EXPECT_NEAR(t.volume / (m1 + m2), 1.0, tol);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(t.inertia_per_density[k] / expected[k], 1.0, tol);

  // Body x through both centres; the centroid divides them in the ratio of the volumes.
  EXPECT_NEAR(std::abs(t.sphere_centres[0].x()), d1, 1e-3 * distance);
  EXPECT_NEAR(std::abs(t.sphere_centres[1].x()), d2, 1e-3 * distance);
  EXPECT_LT(t.sphere_centres[0].x() * t.sphere_centres[1].x(), 0.0);
  for (const Vec3& c : t.sphere_centres)
    EXPECT_LT(c.tail<2>().norm(), 1e-3 * distance);
  EXPECT_NEAR(t.aspect_ratio, (distance + r1 + r2) / (2 * r1), 1e-3);
  EXPECT_NEAR(t.bounding_radius, d2 + r2, 1e-3 * distance);
}

TEST(UnionTemplate, ReproducesExactCollinearChain) {
  const ClumpTemplate exact = protocol_template(1.5, r_eq);
  const ClumpTemplate t = union_template(exact.sphere_centres, exact.sphere_radii);
  const double tol = t.volume_relative_error;
  EXPECT_LT(tol, 1e-3);
  EXPECT_NEAR(t.volume / exact.volume, 1.0, tol);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(t.inertia_per_density[k] / exact.inertia_per_density[k], 1.0, tol);
  EXPECT_NEAR(t.aspect_ratio, 1.5, 1e-6);
  EXPECT_NEAR(t.bounding_radius, exact.bounding_radius, 1e-3 * exact.bounding_radius);

  // Scaling to a target volume is exact in volume and scales the moments by length^5; the moments
  // then carry their own error plus 5/3 of the volume's.
  const double target = 8 * exact.volume;
  const ClumpTemplate big = union_template(exact.sphere_centres, exact.sphere_radii, target);
  EXPECT_NEAR(big.volume / target, 1.0, 1e-12);
  EXPECT_NEAR(big.sphere_radii[0], 2 * exact.sphere_radii[0], 1e-3 * exact.sphere_radii[0]);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(big.inertia_per_density[k] / (32 * exact.inertia_per_density[k]), 1.0,
                3 * big.volume_relative_error);
}

TEST(UnionTemplate, RotatedTranslatedChainKeepsMomentsAndLongAxisOnX) {
  const ClumpTemplate exact = protocol_template(2.5, r_eq);
  std::vector<Vec3> moved;
  for (const Vec3& c : exact.sphere_centres)
    moved.push_back(rotated(c) + Vec3(5e-3, -3e-3, 2e-3));

  const ClumpTemplate t = union_template(moved, exact.sphere_radii);

  const double tol = t.volume_relative_error;
  EXPECT_LT(tol, 1e-3);
  EXPECT_NEAR(t.volume / exact.volume, 1.0, tol);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(t.inertia_per_density[k] / exact.inertia_per_density[k], 1.0, tol);
  const double r = exact.sphere_radii[0];
  for (std::size_t i = 0; i < moved.size(); ++i) {
    EXPECT_NEAR(std::abs(t.sphere_centres[i].x()), std::abs(exact.sphere_centres[i].x()), 1e-3 * r);
    EXPECT_LT(t.sphere_centres[i].tail<2>().norm(), 1e-3 * r);
  }
}

// An asymmetric shape: four unequal, partly overlapping spheres, not coplanar.
struct Shape {
  std::vector<Vec3> centres{{0, 0, 0}, {1.2, 0, 0}, {0.3, 0.9, 0}, {0.4, 0.2, 0.7}};
  std::vector<double> radii{1.0, 0.8, 0.6, 0.5};
};

double triple(const std::vector<Vec3>& c) {
  return (c[1] - c[0]).cross(c[2] - c[0]).dot(c[3] - c[0]);
}

TEST(UnionTemplate, AsymmetricShapeIsFrameIndependentAndRightHanded) {
  const Shape shape;
  const ClumpTemplate a = union_template(shape.centres, shape.radii);
  std::vector<Vec3> moved;
  for (const Vec3& c : shape.centres)
    moved.push_back(rotated(c) + Vec3(-4, 7, 0.5));
  const ClumpTemplate b = union_template(moved, shape.radii);

  const double tol = a.volume_relative_error + b.volume_relative_error;
  EXPECT_LT(a.volume_relative_error, 1e-3);
  EXPECT_NEAR(b.volume / a.volume, 1.0, tol);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(b.inertia_per_density[k] / a.inertia_per_density[k], 1.0, tol);
  EXPECT_LT(a.inertia_per_density[0], a.inertia_per_density[1]);
  EXPECT_LT(a.inertia_per_density[1], a.inertia_per_density[2]);

  // The body frame is a proper rotation of the input frame, and the same in both inputs up to
  // the sign of each axis.
  EXPECT_GT(triple(a.sphere_centres) * triple(shape.centres), 0.0);
  EXPECT_GT(triple(b.sphere_centres) * triple(shape.centres), 0.0);
  for (std::size_t i = 0; i < shape.centres.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(std::abs(b.sphere_centres[i][k]), std::abs(a.sphere_centres[i][k]), 1e-3);
  }

  // Already in its principal frame: a second pass finds the centroid at the origin and the same
  // axes.
  const ClumpTemplate again = union_template(a.sphere_centres, a.sphere_radii);
  for (std::size_t i = 0; i < shape.centres.size(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(std::abs(again.sphere_centres[i][k]), std::abs(a.sphere_centres[i][k]), 1e-3);
}

TEST(ClumpTemplateErrors, BadShapesThrowWithKey) {
  const std::string ar = "specimen.aspect_ratio";
  expect_input_error([] { collinear_template(0.9, 5, r_eq); }, ar);
  expect_input_error([] { collinear_template(std::nan(""), 5, r_eq); }, ar);
  expect_input_error([] { collinear_template(1.5, 0, r_eq); }, ar);
  expect_input_error([] { collinear_template(1.5, 1, r_eq); }, ar);
  expect_input_error([] { collinear_template(2.0, 2, r_eq); }, ar); // s = 2r: touching only
  expect_input_error([] { collinear_template(3.0, 2, r_eq); }, ar);
  expect_input_error([] { collinear_template(1.5, 6, 0.0); }, "specimen.equivalent_radius");
  expect_input_error([] { protocol_template(1.6); }, ar);
  try {
    protocol_template(3.0);
    ADD_FAILURE() << "AR 3 is not a protocol shape";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("1.25"), std::string::npos) << message;
    EXPECT_NE(message.find("specimen.subspheres"), std::string::npos) << message;
  }

  const std::string tmpl = "specimen.template";
  expect_input_error([] { union_template({}, {}); }, tmpl);
  expect_input_error([] { union_template({Vec3::Zero()}, {1.0, 2.0}); }, tmpl);
  expect_input_error([] { union_template({Vec3::Zero(), Vec3::UnitX()}, {1.0, 0.0}); }, tmpl);
  expect_input_error([] { union_template({Vec3::Zero()}, {-1.0}); }, tmpl);
  expect_input_error(
      [] { union_template({Vec3(std::numeric_limits<double>::infinity(), 0, 0)}, {1.0}); }, tmpl);
  expect_input_error([] { union_template({Vec3::Zero()}, {1.0}, -1.0); }, tmpl);
}

} // namespace
} // namespace g0lab::shape
