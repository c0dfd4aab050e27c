#include "g0lab/io/prepare_input.hpp"

#include "g0lab/io/results.hpp"
#include "g0lab/io/toml_reader.hpp"

#include <cmath>

#include <fmt/format.h>
#include <unistd.h>

namespace g0lab::io {

namespace {

const toml::table* section(const toml::table& root, const char* name) {
  const toml::node* node = root.get(name);
  if (node && !node->is_table())
    throw InputError(name, "must be a [section]");
  return node ? node->as_table() : nullptr;
}

} // namespace

namespace {

// A specimen that cannot fit is refused before anything is allocated. Per subsphere: its arrays
// (about 100 B) and its share of the neighbour list with contact history (up to some 20 listed
// pairs of about 40 B in a loose packing with the largest skin); per clump its state (about
// 400 B). Within a factor of two: the aim is a clear message instead of std::bad_alloc.
void check_memory_fits(const SpecimenInput& s) {
  const double clumps = s.generation.particles;
  const double spheres = clumps * static_cast<double>(subspheres_per_clump(s));
  const double bytes = spheres * 1000.0 + clumps * 400.0;
  const double physical =
      static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (physical > 0 && bytes > 0.8 * physical)
    throw InputError("specimen.particles",
                     fmt::format("{:g} clumps of {} subspheres need about {:.0f} GB, more than "
                                 "this machine's {:.0f} GB of memory holds; use fewer particles "
                                 "or subspheres",
                                 clumps, subspheres_per_clump(s), bytes / 1e9, physical / 1e9));
}

} // namespace

PrepareInput read_specimen_file(const std::string& path) {
  const toml::table root = parse_toml_file(path);
  check_sections(root, {"specimen", "material", "preparation"}, path);
  if (!root.contains("specimen"))
    throw InputError("specimen", fmt::format("{} has no [specimen] table; a specimen file needs "
                                             "one (particles, aspect_ratio, seed, ...)",
                                             path));
  return read_prepare_input(root);
}

PrepareInput read_prepare_input(const toml::table& root) {
  PrepareInput in;
  {
    TableReader r(section(root, "specimen"), "specimen");
    auto& s = in.specimen;
    s.generation.particles = static_cast<int>(r.integer("particles", 4000, 1, 2'000'000));
    s.aspect_ratio = r.number("aspect_ratio", 1.5, 1.0, 10.0);
    s.subspheres = static_cast<int>(r.integer("subspheres", 0, 0, 100));
    s.spheres = r.rows("template_spheres_mm", 4);
    const std::string orientation = r.choice("orientation", "random", {"random", "deposition"});
    const auto angle = r.optional_number("deposition_angle_deg", 0.0, 90.0, "degrees");
    if (orientation == "random" && angle && r.has("orientation"))
      throw InputError("specimen.deposition_angle_deg",
                       "given together with orientation = \"random\"; remove one of them");
    if (orientation == "deposition" && !angle)
      throw InputError("specimen.deposition_angle_deg",
                       "orientation = \"deposition\" needs deposition_angle_deg (0 to 90)");
    if (angle)
      s.generation.deposition_angle = *angle * pi / 180.0;
    s.generation.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, INT64_MAX));
    s.generation.initial_solid_fraction = r.number("initial_solid_fraction", 0.25, 0.01, 0.45);
    s.generation.attempts_per_clump =
        static_cast<int>(r.integer("placement_attempts", 20000, 1, 100'000'000));
    s.equivalent_radius = 1e-3 * r.number("equivalent_radius_mm", 1.0, 1e-3, 1e3, "mm");
    s.generation.periodic = r.choice("boundary", "walls", {"walls", "periodic"}) == "periodic";
    s.generation.shear_stress_control =
        r.choice("shear_control", "strain", {"strain", "stress"}) == "stress";
    if (s.generation.shear_stress_control && !s.generation.periodic)
      throw InputError("specimen.shear_control",
                       "\"stress\" drives the shears of a periodic cell; walls take no shear "
                       "(set boundary = \"periodic\" or remove shear_control)");
    r.finish();
    make_template(s); // shape errors surface now, before anything runs
    check_memory_fits(s);
  }
  {
    TableReader r(section(root, "material"), "material");
    auto& m = in.material;
    m.density = r.number("density_kg_m3", 2500.0, 1.0, 1e5, "kg/m^3");
    m.shear_modulus = 1e9 * r.number("shear_modulus_GPa", 29.0, 1e-6, 1e4, "GPa");
    m.poisson_ratio = r.number("poisson_ratio", 0.15, 0.0, 0.49);
    m.wall_friction = r.number("wall_friction", 0.0, 0.0, 10.0);
    m.local_damping = r.number("local_damping", 0.7, 0.0, 0.99);
    m.density_scaling = r.number("density_scaling", 1.0, 1.0, 1e8);
    r.finish();
  }
  {
    TableReader r(section(root, "preparation"), "preparation");
    auto& p = in.preparation;
    p.method = r.choice("method", "servo", {"servo", "fire"}) == "fire" ? PreparationMethod::fire
                                                                        : PreparationMethod::servo;
    p.friction = r.number("friction", 0.0, 0.0, 10.0);
    p.confining_pressure = 1e3 * r.number("confining_pressure_kPa", 500.0, 1e-3, 1e6, "kPa");
    p.rotation_lock_pressure = 1e3 * r.number("rotation_lock_pressure_kPa", 0.0, 0.0, 1e6, "kPa");
    p.probe_friction = r.number("probe_friction", 0.5, 0.0, 10.0);
    p.rotation_free_ratio = r.number("rotation_free_ratio", 1e-3, 1e-12, 1.0);
    p.equilibrium_ratio = r.number("equilibrium_ratio", 1e-5, 1e-12, 1.0);
    p.stress_tolerance = r.number("stress_tolerance", 0.005, 1e-8, 0.5);
    p.timestep_fraction = r.number("timestep_fraction", 0.5, 1e-4, 0.7);
    p.skin = 1e-3 * r.number("skin_mm", 0.1, 1e-6, 10.0, "mm");
    p.rest_steps = r.integer("rest_steps", 10000, 0, 100'000'000);
    p.servo.gain = r.number("servo_gain", 0.1, 1e-6, 1.0);
    p.servo.max_strain_rate = r.number("max_strain_rate_per_s", 5.0, 1e-6, 1e4, "1/s");
    p.servo.approach_strain_rate = r.number("approach_strain_rate_per_s", 50.0, 1e-6, 1e5, "1/s");
    p.servo.approach_stress_fraction = r.number("approach_stress_fraction", 0.05, 0.0, 1.0);
    p.limits.max_steps = r.integer("max_steps", 10'000'000, 1, INT64_MAX);
    p.limits.log_interval = static_cast<int>(r.integer("log_interval", 2000, 1, 100'000'000));
    r.finish();
  }
  if (in.specimen.generation.periodic && in.preparation.method == PreparationMethod::fire)
    throw InputError("preparation.method",
                     "\"fire\" relaxes the walls, not a periodic cell; with specimen.boundary = "
                     "\"periodic\" use method = \"servo\"");
  return in;
}

shape::ClumpTemplate make_template(const SpecimenInput& s) {
  if (!s.spheres.empty()) {
    std::vector<Vec3> centres;
    std::vector<double> radii;
    for (const auto& row : s.spheres) {
      centres.emplace_back(1e-3 * row[0], 1e-3 * row[1], 1e-3 * row[2]);
      radii.push_back(1e-3 * row[3]);
    }
    const double volume = 4.0 / 3.0 * pi * std::pow(s.equivalent_radius, 3);
    return shape::union_template(centres, radii, volume);
  }
  if (s.subspheres > 0)
    return shape::collinear_template(s.aspect_ratio, s.subspheres, s.equivalent_radius);
  return shape::protocol_template(s.aspect_ratio, s.equivalent_radius);
}

std::size_t subspheres_per_clump(const SpecimenInput& s) {
  if (!s.spheres.empty())
    return s.spheres.size();
  if (s.subspheres > 0)
    return static_cast<std::size_t>(s.subspheres);
  return shape::protocol_template(s.aspect_ratio, s.equivalent_radius).sphere_radii.size();
}

StoredStepping read_stepping(const std::filesystem::path& input_json) {
  const nlohmann::json prep = read_json(input_json).at("preparation");
  return {prep.at("skin_mm").get<double>() * 1e-3, prep.at("servo_gain").get<double>(),
          prep.at("max_strain_rate_per_s").get<double>()};
}

nlohmann::json to_json(const PrepareInput& in) {
  const auto& s = in.specimen;
  const auto& m = in.material;
  const auto& p = in.preparation;
  nlohmann::json spec = {{"particles", s.generation.particles},
                         {"aspect_ratio", s.aspect_ratio},
                         {"subspheres", s.subspheres},
                         {"orientation", s.generation.deposition_angle ? "deposition" : "random"},
                         {"seed", s.generation.seed},
                         {"initial_solid_fraction", s.generation.initial_solid_fraction},
                         {"placement_attempts", s.generation.attempts_per_clump},
                         {"equivalent_radius_mm", s.equivalent_radius * 1e3}};
  if (s.generation.deposition_angle)
    spec["deposition_angle_deg"] = *s.generation.deposition_angle * 180.0 / pi;
  if (!s.spheres.empty())
    spec["template_spheres_mm"] = s.spheres;
  // Only where it is not the default, so that a walled specimen's input (and its study folder's
  // name, a hash of it) stays what it was before the key existed.
  if (s.generation.periodic)
    spec["boundary"] = "periodic";
  if (s.generation.shear_stress_control)
    spec["shear_control"] = "stress";
  return {{"specimen", spec},
          {"material",
           {{"density_kg_m3", m.density},
            {"shear_modulus_GPa", m.shear_modulus / 1e9},
            {"poisson_ratio", m.poisson_ratio},
            {"wall_friction", m.wall_friction},
            {"local_damping", m.local_damping},
            {"density_scaling", m.density_scaling}}},
          {"preparation",
           {{"method", method_name(p.method)},
            {"friction", p.friction},
            {"confining_pressure_kPa", p.confining_pressure / 1e3},
            {"rotation_lock_pressure_kPa", p.rotation_lock_pressure / 1e3},
            {"probe_friction", p.probe_friction},
            {"rotation_free_ratio", p.rotation_free_ratio},
            {"equilibrium_ratio", p.equilibrium_ratio},
            {"stress_tolerance", p.stress_tolerance},
            {"timestep_fraction", p.timestep_fraction},
            {"skin_mm", p.skin * 1e3},
            {"rest_steps", p.rest_steps},
            {"servo_gain", p.servo.gain},
            {"max_strain_rate_per_s", p.servo.max_strain_rate},
            {"approach_strain_rate_per_s", p.servo.approach_strain_rate},
            {"approach_stress_fraction", p.servo.approach_stress_fraction},
            {"max_steps", p.limits.max_steps},
            {"log_interval", p.limits.log_interval}}}};
}

} // namespace g0lab::io
