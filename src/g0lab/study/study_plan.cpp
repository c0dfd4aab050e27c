#include "g0lab/study/study_plan.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include <fmt/format.h>

namespace g0lab::study {

namespace {

const std::vector<std::string> sweep_names = {
    "p0", "friction", "deposition_angle", "aspect_ratio", "particles", "seed", "boundary", "base"};
const std::vector<std::string> measurement_names = {"probe", "linear"};

// The base specimen with one swept parameter set, in the units of its key. A negative
// deposition angle stands for random orientation; a boundary sweep's values are 0 for walls and
// 1 for a periodic cell.
toml::table with_sweep(toml::table base, const std::string& sweep, double value) {
  for (const char* section : {"specimen", "material", "preparation"})
    if (!base.contains(section))
      base.insert(section, toml::table{});
  auto& specimen = *base["specimen"].as_table();
  auto& preparation = *base["preparation"].as_table();
  if (sweep == "p0")
    preparation.insert_or_assign("confining_pressure_kPa", value);
  if (sweep == "friction")
    preparation.insert_or_assign("friction", value);
  if (sweep == "aspect_ratio")
    specimen.insert_or_assign("aspect_ratio", value);
  if (sweep == "particles")
    specimen.insert_or_assign("particles", static_cast<std::int64_t>(value));
  if (sweep == "seed")
    specimen.insert_or_assign("seed", static_cast<std::int64_t>(value));
  if (sweep == "boundary")
    specimen.insert_or_assign("boundary", value > 0 ? "periodic" : "walls");
  if (sweep == "deposition_angle") {
    specimen.erase("orientation");
    specimen.erase("deposition_angle_deg");
    if (value >= 0)
      specimen.insert("deposition_angle_deg", value);
  }
  return base;
}

std::string readable_label(const io::PrepareInput& in) {
  const auto& g = in.specimen.generation;
  const std::string orientation =
      g.deposition_angle ? fmt::format("dep{:g}", *g.deposition_angle * 180 / pi) : "random";
  return fmt::format("ar{:g}-{}-mu{:g}-p{:g}-n{}-s{}{}", in.specimen.aspect_ratio, orientation,
                     in.preparation.friction, in.preparation.confining_pressure / 1e3, g.particles,
                     g.seed, g.periodic ? "-periodic" : "");
}

// Folder name: readable, plus a hash of every resolved input so any change makes a new folder.
std::string specimen_id(const io::PrepareInput& in, const std::string& continues) {
  const std::string key = io::to_json(in).dump() + "|" + continues;
  return fmt::format("{}-{:08x}", readable_label(in),
                     static_cast<std::uint32_t>(std::hash<std::string>{}(key)&0xffffffffu));
}

const toml::table* table_at(const toml::table& root, const std::string& key) {
  const toml::node* node = root.get(key);
  if (node && !node->is_table())
    throw InputError(key, "must be a [section]");
  return node ? node->as_table() : nullptr;
}

// Parses the base tables under a sweep, naming the series in any error.
io::PrepareInput resolve(const toml::table& table, const std::string& series) {
  try {
    io::check_sections(table, {"specimen", "material", "preparation"}, "[base]");
    return io::read_prepare_input(table);
  } catch (const InputError& e) {
    throw InputError("base." + e.key(), fmt::format("{} (in series '{}')", e.what(), series));
  }
}

} // namespace

namespace {

// The [study] table: what every series shares unless it says otherwise.
struct StudyDefaults {
  std::vector<std::string> measurements;
  double dense_friction = 0.0, loose_friction = 0.5;
  // Realizations: every specimen of every series is repeated over these seeds (none: the base
  // specimen's seed alone, as the base file says).
  std::vector<std::int64_t> seeds;
  // Rows that are not a small-strain elastic response (study/elastic_checks.hpp) in the fits,
  // summary and claims too.
  bool include_not_elastic = false;
  std::string reference; // a CSV file, relative to the study file's folder
};

StudyDefaults read_study_table(const toml::table& root, StudyPlan& plan) {
  io::TableReader study(table_at(root, "study"), "study");
  StudyDefaults d;
  plan.name = study.text("name", "study");
  d.measurements = study.strings("measurements", {"probe", "linear"}, measurement_names);
  d.dense_friction = study.number("dense_friction", 0.0, 0.0, 10.0);
  d.loose_friction = study.number("loose_friction", 0.5, 0.0, 10.0);
  d.seeds = study.integers("seeds", {}, 0, INT64_MAX);
  d.include_not_elastic = study.flag("include_not_elastic", false);
  d.reference = study.text("reference", "");
  plan.empirical = study.strings("empirical", {}, empirical_relations);
  study.finish();
  return d;
}

// The [probe] and [stiffness] tables: how every specimen is measured.
void read_measurement_tables(const toml::table& root, StudyPlan& plan) {
  io::TableReader probe(table_at(root, "probe"), "probe");
  plan.probe.strain_rate = probe.number("strain_rate_per_s", 5e-4, 1e-9, 1.0, "1/s");
  plan.probe.gamma_levels = probe.numbers("gamma", {1e-6}, 1e-9, 1e-2);
  plan.probe.check_rate = probe.flag("check_rate", false);
  plan.probe.max_holds =
      static_cast<int>(probe.integer("max_holds", plan.probe.max_holds, 1, 10000));
  plan.probe.probe_creeping = probe.choice("creep", "probe", {"probe", "refuse"}) == "probe";
  ProbeConditioning& c = plan.probe.conditioning;
  c.unload_fraction = probe.number("unload_reload", 0.0, 0.0, 0.49);
  c.rest_friction = probe.number("rest_friction", 0.0, 0.0, 10.0);
  c.steps = probe.integer("conditioning_steps", c.steps, 1, 100000000);
  probe.finish();
  io::TableReader stiffness(table_at(root, "stiffness"), "stiffness");
  plan.stiffness.strain = stiffness.number("strain", 1e-6, 1e-12, 1e-3);
  plan.stiffness.path_steps =
      static_cast<int>(stiffness.integer("path_steps", plan.stiffness.path_steps, 0, 1000));
  plan.stiffness.prestress = stiffness.flag("prestress", false);
  linear::check_stiffness_options(plan.stiffness); // e.g. path_steps = 1
  stiffness.finish();
}

// One [[series]] table, checked.
struct SeriesSpec {
  std::string name, sweep;
  std::vector<double> values; // -1: random orientation (deposition_angle); p0 ascending
  std::vector<std::int64_t> seeds;
  std::vector<std::string> densities, measurements;
};

SeriesSpec read_series(const toml::node& node, std::size_t k, const StudyDefaults& defaults,
                       std::set<std::string>& names) {
  const std::string where = fmt::format("series[{}]", k);
  const toml::table* t = node.as_table();
  if (!t)
    throw InputError(where, "must be a [[series]] table");
  io::TableReader r(t, where);
  SeriesSpec s;
  s.name = r.text("name", fmt::format("series{}", k + 1));
  if (!names.insert(s.name).second)
    throw InputError(r.dotted("name"), "two series share the name " + s.name);
  s.sweep = r.choice("sweep", "", sweep_names);
  if (s.sweep.empty())
    throw InputError(r.dotted("sweep"), "is required (one of p0, friction, ...)");
  if (s.sweep == "base")
    s.values = {0.0};
  else if (s.sweep == "boundary")
    for (const std::string& b : r.strings("values", {}, {"walls", "periodic"}))
      s.values.push_back(b == "periodic" ? 1.0 : 0.0);
  else
    s.values = r.numbers("values", {}, -1e9, 1e9);
  if (s.values.empty())
    throw InputError(r.dotted("values"), "is required: the values the sweep takes");
  if (s.sweep == "particles" || s.sweep == "seed")
    for (double v : s.values)
      if (v != std::floor(v) || v < 0)
        throw InputError(r.dotted("values"),
                         fmt::format("a {} sweep takes whole numbers, got {:g}", s.sweep, v));
  if (s.sweep == "seed" && r.has("seeds"))
    throw InputError(r.dotted("seeds"),
                     "a seed sweep sets the seeds by its values; remove 'seeds' from it");
  // A seed sweep's values are its realizations; any other series repeats over the seeds.
  if (s.sweep != "seed")
    s.seeds = r.integers("seeds", defaults.seeds, 0, INT64_MAX);
  s.densities = r.strings("densities", {"dense"}, {"dense", "loose"});
  if (s.sweep == "friction")
    s.densities = {"dense"}; // its values set the friction
  s.measurements = r.strings("measurements", defaults.measurements, measurement_names);
  const bool include_random = r.flag("include_random", s.sweep == "deposition_angle");
  r.finish();
  if (s.sweep == "deposition_angle" && include_random)
    s.values.push_back(-1.0);
  if (s.sweep == "p0")
    std::sort(s.values.begin(), s.values.end());
  return s;
}

// Adds the specimens of the series to the plan, each once (a specimen two series share gets the
// rows and measurements of both), and a chain per pressure series and seed.
class PlanBuilder {
public:
  PlanBuilder(StudyPlan& plan, const toml::table& base, const StudyDefaults& defaults)
      : plan_(plan), base_(base), defaults_(defaults) {}

  void add_series(const SeriesSpec& s) {
    for (const std::string& density : s.densities) {
      toml::table dense_or_loose = base_;
      if (!dense_or_loose.contains("preparation"))
        dense_or_loose.insert("preparation", toml::table{});
      if (s.sweep != "friction")
        dense_or_loose["preparation"].as_table()->insert_or_assign(
            "friction", density == "dense" ? defaults_.dense_friction : defaults_.loose_friction);
      // One pass without a seed override when the study names no seeds; a pressure chain is
      // repeated whole for each seed.
      const std::size_t passes = s.seeds.empty() ? 1 : s.seeds.size();
      for (std::size_t pass = 0; pass < passes; ++pass)
        add_realization(s, density,
                        s.seeds.empty() ? dense_or_loose
                                        : with_sweep(dense_or_loose, "seed",
                                                     static_cast<double>(s.seeds[pass])));
    }
  }

private:
  void add_realization(const SeriesSpec& s, const std::string& density,
                       const toml::table& realization) {
    Chain chain;
    std::string previous;
    for (double v : s.values) {
      const io::PrepareInput in = resolve(with_sweep(realization, s.sweep, v), s.name);
      RowSpec row{s.name, s.sweep, density};
      if (s.sweep == "friction")
        row.density = v == defaults_.dense_friction
                          ? "dense"
                          : (v == defaults_.loose_friction ? "loose" : "intermediate");
      const std::string continues = s.sweep == "p0" ? previous : "";
      const int idx = add(in, continues, s.measurements, row);
      if (s.sweep == "p0") {
        previous = plan_.specimens[idx].id;
        chain.specimens.push_back(idx);
      }
    }
    if (!chain.specimens.empty())
      plan_.chains.push_back(chain);
  }

  int add(const io::PrepareInput& in, const std::string& continues,
          const std::vector<std::string>& measurements, const RowSpec& row) {
    const std::string id = specimen_id(in, continues);
    auto [it, fresh] = index_of_.emplace(id, static_cast<int>(plan_.specimens.size()));
    if (fresh)
      plan_.specimens.push_back({id, in, continues, {}, {}});
    SpecimenPlan& sp = plan_.specimens[it->second];
    for (const auto& m : measurements)
      if (std::find(sp.measurements.begin(), sp.measurements.end(), m) == sp.measurements.end())
        sp.measurements.push_back(m);
    sp.rows.push_back(row);
    return it->second;
  }

  StudyPlan& plan_;
  const toml::table& base_;
  const StudyDefaults& defaults_;
  std::map<std::string, int> index_of_;
};

// Every specimen not in a pressure chain runs alone.
void add_single_chains(StudyPlan& plan) {
  std::vector<bool> chained(plan.specimens.size(), false);
  for (const auto& c : plan.chains)
    for (int i : c.specimens)
      chained[i] = true;
  for (std::size_t i = 0; i < plan.specimens.size(); ++i)
    if (!chained[i])
      plan.chains.push_back({{static_cast<int>(i)}});
}

} // namespace

StudyPlan read_study(const std::string& path) {
  const toml::table root = io::parse_toml_file(path);
  io::check_sections(root, {"study", "base", "probe", "stiffness", "series"}, path);
  StudyPlan plan;
  const StudyDefaults defaults = read_study_table(root, plan);
  read_measurement_tables(root, plan);
  const toml::table* base_node = table_at(root, "base");
  const toml::table base = base_node ? *base_node : toml::table{};

  const toml::array* series = root.get("series") ? root.get("series")->as_array() : nullptr;
  if (!series || series->empty())
    throw InputError("series", "a study needs at least one [[series]] (name, sweep, values)");
  std::set<std::string> names;
  PlanBuilder builder(plan, base, defaults);
  for (std::size_t k = 0; k < series->size(); ++k)
    builder.add_series(read_series((*series)[k], k, defaults, names));
  add_single_chains(plan);
  for (const SpecimenPlan& sp : plan.specimens)
    check_conditioning(plan.probe.conditioning, sp.input.preparation.probe_friction);
  if (!defaults.reference.empty()) {
    namespace fs = std::filesystem;
    plan.reference_file = fs::path(defaults.reference).is_absolute()
                              ? fs::path(defaults.reference)
                              : fs::path(path).parent_path() / defaults.reference;
    plan.reference = read_reference_csv(plan.reference_file, names);
  }
  plan.resolved = {{"name", plan.name},
                   {"file", path},
                   {"specimens", plan.specimens.size()},
                   {"dense_friction", defaults.dense_friction},
                   {"loose_friction", defaults.loose_friction},
                   {"seeds", defaults.seeds},
                   {"include_not_elastic", defaults.include_not_elastic},
                   {"reference", defaults.reference},
                   {"empirical", plan.empirical},
                   {"probe_creep", plan.probe.probe_creeping ? "probe" : "refuse"},
                   {"probe_strain_rate_per_s", plan.probe.strain_rate},
                   {"probe_gamma", plan.probe.gamma_levels},
                   {"probe_unload_reload", plan.probe.conditioning.unload_fraction},
                   {"probe_rest_friction", plan.probe.conditioning.rest_friction},
                   {"stiffness_strain", plan.stiffness.strain},
                   {"stiffness_path_steps", plan.stiffness.path_steps},
                   {"stiffness_prestress", plan.stiffness.prestress},
                   {"base", io::to_json(resolve(with_sweep(base, "base", 0), "base"))}};
  return plan;
}

void select_series(StudyPlan& plan, const std::vector<std::string>& names,
                   const std::string& option) {
  std::set<std::string> known;
  for (const auto& sp : plan.specimens)
    for (const auto& row : sp.rows)
      known.insert(row.series);
  for (const auto& name : names)
    if (!known.count(name)) {
      std::string list;
      for (const auto& k : known)
        list += (list.empty() ? "" : ", ") + k;
      throw InputError(
          option, fmt::format("no series '{}' in study '{}' (it has: {})", name, plan.name, list));
    }
  const std::set<std::string> wanted(names.begin(), names.end());
  std::vector<bool> keep(plan.specimens.size(), false);
  for (std::size_t i = 0; i < plan.specimens.size(); ++i) {
    auto& rows = plan.specimens[i].rows;
    std::erase_if(rows, [&](const RowSpec& r) { return !wanted.count(r.series); });
    keep[i] = !rows.empty();
  }
  for (const auto& chain : plan.chains)
    if (std::any_of(chain.specimens.begin(), chain.specimens.end(), [&](int i) { return keep[i]; }))
      for (int i : chain.specimens)
        keep[i] = true;
  std::vector<int> new_index(plan.specimens.size(), -1);
  std::vector<SpecimenPlan> kept;
  for (std::size_t i = 0; i < plan.specimens.size(); ++i)
    if (keep[i]) {
      new_index[i] = static_cast<int>(kept.size());
      kept.push_back(std::move(plan.specimens[i]));
    }
  std::vector<Chain> chains;
  for (const auto& chain : plan.chains) {
    Chain c;
    for (int i : chain.specimens)
      if (new_index[i] >= 0)
        c.specimens.push_back(new_index[i]);
    if (!c.specimens.empty())
      chains.push_back(std::move(c));
  }
  plan.specimens = std::move(kept);
  plan.chains = std::move(chains);
  plan.resolved["specimens"] = plan.specimens.size();
  plan.resolved["series_selected"] = names;
}

nlohmann::json plan_json(const StudyPlan& plan) {
  nlohmann::json chains = nlohmann::json::array();
  for (const auto& chain : plan.chains) {
    nlohmann::json specimens = nlohmann::json::array();
    for (int i : chain.specimens)
      specimens.push_back(
          {{"id", plan.specimens[i].id}, {"measurements", plan.specimens[i].measurements}});
    chains.push_back(specimens);
  }
  return {{"study", plan.name}, {"chains", chains}};
}

void write_plan(const StudyPlan& plan, const std::filesystem::path& file) {
  io::write_json(plan_json(plan), file);
}

} // namespace g0lab::study
