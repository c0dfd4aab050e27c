// Bad input stops with a message naming the key; good input resolves to SI units.
#include "g0lab/io/prepare_input.hpp"
#include "g0lab/io/toml_reader.hpp"

#include <gtest/gtest.h>

namespace g0lab::io {
namespace {

PrepareInput parse(const std::string& text) {
  return read_prepare_input(toml::parse(text));
}

// The InputError's key for `text`, or "" when it parses.
std::string rejected_key(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.key();
  }
  return "";
}

TEST(PrepareInput, DefaultsAreTheProtocolAndUnitsResolveToSI) {
  const auto in = parse("[preparation]\nconfining_pressure_kPa = 200\nskin_mm = 0.05\n");
  EXPECT_EQ(in.specimen.generation.particles, 4000);
  EXPECT_DOUBLE_EQ(in.material.shear_modulus, 29e9);
  EXPECT_DOUBLE_EQ(in.material.poisson_ratio, 0.15);
  EXPECT_DOUBLE_EQ(in.material.local_damping, 0.7);
  EXPECT_DOUBLE_EQ(in.preparation.confining_pressure, 200e3);
  EXPECT_DOUBLE_EQ(in.preparation.skin, 0.05e-3);
  EXPECT_DOUBLE_EQ(in.preparation.probe_friction, 0.5);
  EXPECT_FALSE(in.specimen.generation.deposition_angle.has_value());
  EXPECT_EQ(in.preparation.method, PreparationMethod::servo); // the protocol's reference path
  EXPECT_EQ(parse("[preparation]\nmethod = \"fire\"\n").preparation.method,
            PreparationMethod::fire);
  const auto dep = parse("[specimen]\ndeposition_angle_deg = 45\n");
  EXPECT_NEAR(*dep.specimen.generation.deposition_angle, pi / 4, 1e-15);
}

// Walls by default; a periodic cell on request, recorded in input.json only then (so that a
// walled specimen's input, and the hash that names its study folder, stay as they were); FIRE
// relaxes walls only.
TEST(PrepareInput, BoundaryIsWallsOrAPeriodicCell) {
  EXPECT_FALSE(parse("").specimen.generation.periodic);
  EXPECT_FALSE(to_json(parse("")).at("specimen").contains("boundary"));
  const auto periodic = parse("[specimen]\nboundary = \"periodic\"\n");
  EXPECT_TRUE(periodic.specimen.generation.periodic);
  EXPECT_EQ(to_json(periodic).at("specimen").at("boundary"), "periodic");
  EXPECT_EQ(rejected_key("[specimen]\nboundary = \"box\"\n"), "specimen.boundary");
  EXPECT_EQ(rejected_key("[specimen]\nboundary = \"periodic\"\n[preparation]\nmethod = \"fire\"\n"),
            "preparation.method");
}

// A cell's shears are held at zero strain by default, or servo-controlled to zero stress;
// recorded only when not the default, and refused between walls, which take no shear.
TEST(PrepareInput, ACellsShearsAreStrainOrStressControlled) {
  EXPECT_FALSE(
      parse("[specimen]\nboundary = \"periodic\"\n").specimen.generation.shear_stress_control);
  const auto stress = parse("[specimen]\nboundary = \"periodic\"\nshear_control = \"stress\"\n");
  EXPECT_TRUE(stress.specimen.generation.shear_stress_control);
  EXPECT_EQ(to_json(stress).at("specimen").at("shear_control"), "stress");
  EXPECT_FALSE(to_json(parse("[specimen]\nboundary = \"periodic\"\nshear_control = \"strain\"\n"))
                   .at("specimen")
                   .contains("shear_control"));
  EXPECT_EQ(rejected_key("[specimen]\nshear_control = \"stress\"\n"), "specimen.shear_control");
  EXPECT_EQ(rejected_key("[specimen]\nboundary = \"periodic\"\nshear_control = \"free\"\n"),
            "specimen.shear_control");
}

TEST(PrepareInput, BadValuesNameTheirKey) {
  EXPECT_EQ(rejected_key("[specimen]\nparticle = 10\n"), "specimen.particle"); // typo
  EXPECT_EQ(rejected_key("[preparation]\nconfining_pressure_kPa = \"500 kPa\"\n"),
            "preparation.confining_pressure_kPa");                                     // units
  EXPECT_EQ(rejected_key("[preparation]\nfriction = -0.1\n"), "preparation.friction"); // range
  EXPECT_EQ(rejected_key("[specimen]\nparticles = 2.5\n"), "specimen.particles");
  EXPECT_EQ(rejected_key("[specimen]\naspect_ratio = 1.6\n"), "specimen.aspect_ratio"); // no shape
  EXPECT_EQ(rejected_key("[specimen]\norientation = \"random\"\ndeposition_angle_deg = 30\n"),
            "specimen.deposition_angle_deg");
  EXPECT_EQ(rejected_key("[specimen]\norientation = \"deposition\"\n"),
            "specimen.deposition_angle_deg");
  EXPECT_EQ(rejected_key("[material]\npoisson_ratio = 0.6\n"), "material.poisson_ratio");
  EXPECT_EQ(rejected_key("[material]\nshear_modulus_GPa = 0\n"), "material.shear_modulus_GPa");
  EXPECT_EQ(rejected_key("[specimen]\ntemplate_spheres_mm = [[0, 0, 0]]\n"),
            "specimen.template_spheres_mm");
  EXPECT_EQ(rejected_key("specimen = 3\n"), "specimen");
  EXPECT_EQ(rejected_key("[preparation]\nmethod = \"fast\"\n"), "preparation.method");
}

TEST(PrepareInput, MessagesSayHowToFixIt) {
  try {
    parse("[preparation]\nconfining_pressure_kPa = \"500 kPa\"\n");
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("must be a number in kPa"), std::string::npos) << what;
  }
  try {
    parse("[specimen]\nparticle = 10\n");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("particles"), std::string::npos) << e.what(); // lists keys
  }
}

TEST(PrepareInput, UnknownSectionsAreRejected) {
  try {
    check_sections(toml::parse("[specimen]\n[preparations]\n"), {"specimen", "preparation"},
                   "f.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "preparations");
  }
}

TEST(PrepareInput, UserTemplatesUseTheUnionIntegrator) {
  const auto in = parse("[specimen]\ntemplate_spheres_mm = [[0, 0, 0, 0.8], [0.5, 0, 0, 0.8]]\n");
  const auto t = make_template(in.specimen);
  EXPECT_NEAR(t.volume, 4.0 / 3.0 * pi * 1e-9, 1e-3 * t.volume); // scaled to a 2 mm sphere
  EXPECT_EQ(t.sphere_radii.size(), 2u);
}

} // namespace
} // namespace g0lab::io
