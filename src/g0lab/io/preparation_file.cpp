#include "g0lab/io/preparation_file.hpp"

#include "g0lab/core/types.hpp"
#include "g0lab/io/results.hpp"

namespace g0lab::io {

nlohmann::json to_json(const PreparationReport& r) {
  nlohmann::json j = to_json(r.state);
  j["clumps"] = r.clumps;
  j["subspheres"] = r.subspheres;
  j["aspect_ratio"] = r.aspect_ratio;
  j["template"] = r.template_name;
  j["friction_prep"] = r.friction_prep;
  j["friction"] = r.friction;
  j["p0_kPa"] = r.confining_pressure / 1e3;
  j["seed"] = r.seed;
  j["orientation"] = r.deposition_angle ? "deposition" : "random";
  if (r.deposition_angle)
    j["deposition_angle_deg"] = *r.deposition_angle * 180.0 / pi;
  j["threads"] = r.threads;
  j["steps"] = r.result.steps;
  j["time_step_s"] = r.result.time_step;
  j["preparation_method"] = method_name(r.method);
  j["wall_time_s"] = r.wall_time_s;
  j["unbalanced_ratio"] = r.result.stages.back().unbalanced_ratio;
  if (!r.continued_from.empty())
    j["continued_from"] = r.continued_from;
  if (r.resumes > 0)
    j["resumed_from_checkpoint"] = r.resumes;
  for (const StageResult& st : r.result.stages)
    j["stages"].push_back(to_json(st));
  return j;
}

StoredPreparation read_preparation_file(const std::filesystem::path& path) {
  const nlohmann::json j = read_json(path);
  StoredPreparation p;
  p.e0 = number_or_nan(j, "e0");
  p.cn_particle = number_or_nan(j, "cn_particle");
  p.cn_sphere = number_or_nan(j, "cn_sphere");
  p.cn_particle_mech = number_or_nan(j, "cn_particle_mech");
  p.cn_sphere_mech = number_or_nan(j, "cn_sphere_mech");
  p.orientation_anisotropy = number_or_nan(j, "orientation_anisotropy");
  p.contact_normal_anisotropy = number_or_nan(j, "contact_normal_anisotropy");
  p.steps = j.at("steps").get<std::int64_t>();
  p.method = j.value("preparation_method", p.method);
  p.wall_time_s = j.at("wall_time_s").get<double>();
  p.continued_from = j.value("continued_from", std::string{});
  p.confining_pressure = j.at("p0_kPa").get<double>() * 1e3;
  p.time_step = j.at("time_step_s").get<double>();
  return p;
}

} // namespace g0lab::io
