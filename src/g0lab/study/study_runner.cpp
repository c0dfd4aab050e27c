#include "g0lab/study/study_runner.hpp"

#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/core/shell.hpp"
#include "g0lab/core/stop_request.hpp"
#include "g0lab/io/atomic_file.hpp"
#include "g0lab/io/folder_lock.hpp"
#include "g0lab/io/measurement_files.hpp"
#include "g0lab/io/preparation_file.hpp"
#include "g0lab/io/result_rows.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/stiffness_file.hpp"
#include "g0lab/linear/stiffness_solver.hpp"
#include "g0lab/study/claims.hpp"
#include "g0lab/study/elastic_checks.hpp"
#include "g0lab/study/fits.hpp"
#include "g0lab/study/specimen_job.hpp"
#include "g0lab/study/study_plan.hpp"
#include "g0lab/study/study_status.hpp"
#include "g0lab/study/summary.hpp"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <fmt/format.h>

namespace g0lab::study {

namespace fs = std::filesystem;

namespace {

// A probe.json without the held state beside it (an older version's) reruns, so that the linear
// solve can measure that state.
bool probe_is_current(const fs::path& file, const ProbeOptions& o) {
  if (!fs::exists(file) || !fs::exists(file.parent_path() / "probe_start"))
    return false;
  const io::StoredProbe p = io::read_probe_file(file);
  // Files written before the levels asked for were recorded are current if they have as many.
  const std::vector<double>& wanted = o.gamma_levels;
  const bool levels =
      p.gamma_levels_recorded ? p.gamma_levels == wanted : p.gamma_levels.size() == wanted.size();
  const ProbeConditioning& c = o.conditioning;
  return p.strain_rate == o.strain_rate && p.rate_change.has_value() == o.check_rate && levels &&
         p.conditioning.unload_fraction == c.unload_fraction &&
         p.conditioning.rest_friction == c.rest_friction &&
         (!c.any() || p.conditioning.steps == c.steps);
}

// A stiffness.json of another strain or path (or of a version whose path lacked the geometric
// stiffness or the sliding within an increment) reruns.
// One of another state (the probe has since written probe_start) reruns too, and so does a
// periodic specimen's without its tensor.json.
bool stiffness_is_current(const fs::path& file, const linear::StiffnessOptions& options) {
  if (!fs::exists(file))
    return false;
  const io::StoredStiffness s = io::read_stiffness_file(file);
  return s.state == stiffness_state(file.parent_path()) && s.current_path_model &&
         s.periodic == fs::exists(file.parent_path() / "tensor.json") &&
         s.strain == options.strain && s.path_steps == options.path_steps &&
         s.prestress == options.prestress && s.axes == options.axes;
}

// Prepares (or recompresses) and measures one specimen; skips whatever is already finished.
void run_specimen(const StudyPlan& plan, const SpecimenPlan& sp, const fs::path& root,
                  double checkpoint_interval_s, Reporter& reporter) {
  const fs::path dir = root / "specimens" / sp.id;
  if (!fs::exists(dir / "specimen")) {
    const fs::path from = sp.continues.empty() ? fs::path{} : root / "specimens" / sp.continues;
    prepare_to_directory(sp.input, dir, sp.id, reporter, from, checkpoint_interval_s);
  }
  fs::remove_all(dir / "checkpoint"); // left by a kill between the specimen file and its removal
  if (!fs::exists(dir / "analysis.json"))
    analyse_directory(dir);
  // The probe first: the linear solve measures the state it starts from (see stiffness_state).
  const auto wants = [&](const char* m) {
    return std::find(sp.measurements.begin(), sp.measurements.end(), m) != sp.measurements.end();
  };
  // A new probe means a new held state: its stiffness.json goes first, so that a kill between
  // the two cannot leave a solve of the old state looking current.
  if (wants("probe") && !probe_is_current(dir / "probe.json", plan.probe)) {
    fs::remove(dir / "stiffness.json");
    probe_directory(dir, plan.probe, reporter);
  }
  if (wants("linear") && !stiffness_is_current(dir / "stiffness.json", plan.stiffness)) {
    linear::StiffnessOptions o = plan.stiffness;
    o.skin = sp.input.preparation.skin;
    for (const std::string& warning : linear::stiffness_warnings(stiffness_of_directory(dir, o)))
      reporter.warning(fmt::format("{}: {}", dir.string(), warning));
  }
}

// The columns every row of a specimen shares: its input, the prepared state (summary.json,
// analysis.json) and the held state the probe started from; `probe` gets the probe's file.
io::ResultRow specimen_columns(const SpecimenPlan& sp, const fs::path& dir,
                               std::optional<io::StoredProbe>& probe) {
  const auto& g = sp.input.specimen.generation;
  io::ResultRow common;
  common.specimen = sp.id;
  common.aspect_ratio = sp.input.specimen.aspect_ratio;
  if (g.deposition_angle)
    common.deposition_angle_deg = *g.deposition_angle * 180 / pi;
  common.friction_prep = sp.input.preparation.friction;
  common.p0_kPa = sp.input.preparation.confining_pressure / 1e3;
  common.particles = g.particles;
  common.periodic = g.periodic;
  common.seed = g.seed;
  if (fs::exists(dir / failed_file))
    common.error = io::read_json(dir / failed_file).at("error").get<std::string>();
  if (fs::exists(dir / "summary.json")) {
    const io::StoredPreparation p = io::read_preparation_file(dir / "summary.json");
    common.prepared = io::PreparedColumns{.e0 = p.e0,
                                          .cn_particle = p.cn_particle,
                                          .cn_sphere = p.cn_sphere,
                                          .cn_particle_mech = p.cn_particle_mech,
                                          .cn_sphere_mech = p.cn_sphere_mech,
                                          .orientation_anisotropy = p.orientation_anisotropy,
                                          .contact_normal_anisotropy = p.contact_normal_anisotropy,
                                          .steps = p.steps,
                                          .method = p.method,
                                          .wall_time_s = p.wall_time_s,
                                          .continued_from = p.continued_from};
  }
  if (fs::exists(dir / "analysis.json")) {
    const io::StoredAnalysis analysis = io::read_analysis_file(dir / "analysis.json");
    common.orientation_histogram = analysis.orientation_histogram;
    if (analysis.friction)
      common.friction = io::FrictionColumns{"specimen", *analysis.friction};
  }
  // The contacts the measurements start from: the probe's held state where there is one.
  if (fs::exists(dir / "probe.json")) {
    probe = io::read_probe_file(dir / "probe.json");
    if (probe->friction_start)
      common.friction = io::FrictionColumns{"probe_start", *probe->friction_start};
    io::HeldColumns& held = common.held.emplace();
    // The held state still crept: the probe's G0 carries the creep's uncertainty, and the linear
    // solve measures that state without creep.
    if (probe->crept)
      held.crept_per_s = probe->drift_rate;
    if (probe->e0_start)
      held.start =
          io::StartColumns{*probe->e0_start, *probe->cn_particle_start, *probe->cn_sphere_start};
  }
  return common;
}

// The rows of one measurement of a specimen: its answer where it is measured, else G0 and nu0
// null; the linear solve's elastic answer (no Coulomb limit) is a measurement of its own, so
// that the summary, the fits and the figures carry it beside the probe and the Coulomb path.
std::vector<io::ResultRow> measured_rows(io::ResultRow row, const std::string& m,
                                         const fs::path& dir,
                                         const std::optional<io::StoredProbe>& probe) {
  row.measurement = m;
  std::optional<io::StoredStiffness> stiffness;
  if (fs::exists(dir / "stiffness.json"))
    stiffness = io::read_stiffness_file(dir / "stiffness.json");
  const auto response = [](double g0, double nu0) {
    MeasuredResponse r;
    r.g0 = g0;
    r.nu0 = nu0;
    return r;
  };
  const auto check = [&](io::ResultRow& one, MeasuredResponse measured_response) {
    if (stiffness && stiffness->elastic_mpa)
      measured_response.elastic_g0 = stiffness->elastic_mpa->g0 * 1e6;
    const std::string reason = not_elastic_reason(measured_response);
    if (!reason.empty())
      one.not_elastic = reason;
  };
  if (m == "probe" && probe) {
    row.g0_mpa = probe->g0_mpa;
    row.nu0 = probe->nu0;
    row.measure_wall_time_s = probe->wall_time_s;
    io::ProbeColumns& p = row.probe.emplace();
    p.sliding_fraction = probe->sliding_fraction;
    p.g0_secant_mpa = probe->g0_secant_mpa;
    p.small_strain = probe->small_strain;
    p.drift_holds = probe->drift_holds;
    if (probe->crept)
      p.g0_creep_uncertainty_mpa = probe->creep_uncertainty * probe->g0_mpa;
    p.rate_change = probe->rate_change;
    check(row, {probe->g0_mpa * 1e6,
                probe->nu0,
                {},
                probe->linearity_deviation,
                ProbeOptions{}.linearity_tolerance});
  }
  if (m == "linear" && stiffness) {
    const io::StoredStiffness& r = *stiffness;
    row.g0_mpa = r.g0_mpa;
    row.nu0 = r.nu0;
    row.measure_wall_time_s = r.solve_time_s;
    row.solve = io::SolveColumns{r.state, r.slip_converged, r.prestress_mpa, {}};
    if (r.periodic)
      row.solve->tensor = io::read_tensor_columns(dir / "tensor.json");
    check(row, response(r.g0_mpa * 1e6, r.nu0));
    if (r.elastic_mpa) {
      io::ResultRow elastic = row;
      elastic.measurement = "elastic";
      elastic.g0_mpa = r.elastic_mpa->g0;
      elastic.nu0 = r.elastic_mpa->nu0;
      elastic.not_elastic.reset();
      check(elastic, response(r.elastic_mpa->g0 * 1e6, r.elastic_mpa->nu0));
      return {row, elastic};
    }
  }
  return {row};
}

std::vector<io::ResultRow> result_rows(const StudyPlan& plan, const fs::path& root) {
  std::vector<io::ResultRow> rows;
  for (const SpecimenPlan& sp : plan.specimens) {
    const fs::path dir = root / "specimens" / sp.id;
    std::optional<io::StoredProbe> probe;
    const io::ResultRow common = specimen_columns(sp, dir, probe);
    for (const auto& m : sp.measurements)
      for (io::ResultRow& one : measured_rows(common, m, dir, probe))
        for (const RowSpec& spec : sp.rows) {
          one.series = spec.series;
          one.sweep = spec.sweep;
          one.density = spec.density;
          rows.push_back(one);
        }
  }
  return rows;
}

std::string python() {
  return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

fs::path plots_dir() {
  if (const char* env = std::getenv("G0LAB_PLOTS"))
    return env;
  return fs::path(G0LAB_SOURCE_DIR) / "plots";
}

} // namespace

void build_report(const fs::path& out) {
  auto results = io::read_json(out / "results.json");
  if (!results.is_object() || !results.contains("rows"))
    throw FileError(fmt::format("{} has no \"rows\": it is not the results.json of a study",
                                (out / "results.json").string()));
  // The fits, the summary and the claims take the small-strain elastic rows alone, unless the
  // study asks for all (its include_not_elastic).
  const bool include_all =
      results.value("study", nlohmann::json::object()).value("include_not_elastic", false);
  std::vector<io::ResultRow> rows;
  for (io::ResultRow& row : io::result_rows_from_json(results["rows"]))
    if (include_all || !row.not_elastic)
      rows.push_back(std::move(row));
  results["fits"] = study_fits(rows);
  const std::vector<Condition> conditions = summarise(rows);
  results["summary"] = summary_json(conditions);
  results["claims"] = claims_json(check_claims(rows, conditions));
  io::write_atomically(out / "summary.csv", summary_csv(conditions));
  io::write_json(results, out / "results.json");
  for (const char* script : {"study_figures.py", "study_report.py"}) {
    const std::string cmd =
        fmt::format("{} {} {}", python(), shell_quote((plots_dir() / script).string()),
                    shell_quote(out.string()));
    if (std::system(cmd.c_str()) != 0)
      throw RunError(fmt::format("{} failed (is python3-matplotlib installed?): {}", script, cmd));
  }
}

namespace {

// The order in which workers take chains: longest first (cost ~ subspheres), so that the last
// worker does not start a long one alone.
std::vector<int> longest_first(const StudyPlan& plan) {
  std::vector<double> cost(plan.chains.size(), 0.0);
  for (std::size_t c = 0; c < cost.size(); ++c)
    for (int i : plan.chains[c].specimens) {
      const auto& specimen = plan.specimens[i].input.specimen;
      cost[c] +=
          static_cast<double>(specimen.generation.particles) * io::subspheres_per_clump(specimen);
    }
  std::vector<int> order(plan.chains.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cost[a] > cost[b]; });
  return order;
}

// Runs the given chains, `workers` at a time with `threads` each, and records each specimen's
// failure in its folder (failed.json) so that a later collection, and `g0lab status`, see it.
// Returns the number of specimens that failed. On a stop request (core/stop_request.hpp) every
// worker stops where its specimen can resume (a preparation saves a checkpoint first), takes no
// other, and run_chains throws StopRequested once all have stopped. A file that cannot be written
// (WriteError: a full disk) is no specimen's failure: the workers stop taking specimens and
// run_chains rethrows it, as it does anything else that escapes a worker.
int run_chains(const StudyPlan& plan, const std::vector<int>& chains, const fs::path& out,
               int workers, int threads, double checkpoint_interval_s, StudyReporter& reporter) {
  const auto start = std::chrono::steady_clock::now();
  std::atomic<int> next{0};
  std::mutex count;
  int done = 0, failed = 0;
  int total = 0;
  std::atomic<int> stopped{0}; // specimens that stopped at the request
  std::atomic<bool> abort{false};
  std::exception_ptr escaped; // the first exception out of a worker
  for (int c : chains)
    total += static_cast<int>(plan.chains[c].specimens.size());
  const auto chains_of_worker = [&] {
    for (int k; !stop_signal() && !abort && (k = next++) < static_cast<int>(chains.size());) {
      bool chain_failed = false;
      for (int i : plan.chains[chains[k]].specimens) {
        if (stop_signal() || abort)
          return;
        const SpecimenPlan& sp = plan.specimens[i];
        const fs::path dir = out / "specimens" / sp.id;
        const auto t0 = std::chrono::steady_clock::now();
        std::string error;
        fs::remove(dir / failed_file);
        if (chain_failed) {
          error = "not run: an earlier specimen of its pressure chain could not be prepared";
        } else {
          try {
            run_specimen(plan, sp, out, checkpoint_interval_s, reporter);
          } catch (const StopRequested&) {
            ++stopped; // not a failure: the specimen resumes on the next run
            return;
          } catch (const WriteError&) {
            throw;
          } catch (const std::exception& e) {
            error = e.what();
            // The next pressure recompresses this specimen: a failed measurement of it (a probe
            // that still creeps) does not stop the chain, a failed preparation does.
            chain_failed = !fs::exists(dir / "specimen");
          }
        }
        if (!error.empty()) {
          fs::create_directories(dir);
          io::write_json({{"error", error}}, dir / failed_file);
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard lock(count);
        ++done;
        failed += !error.empty();
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        reporter.specimen_finished(
            {done, total, sp.id, error, seconds, elapsed, elapsed / done * (total - done)});
      }
    }
  };
  const auto work = [&] {
    set_openmp_thread_count(threads);
    try {
      chains_of_worker();
    } catch (...) {
      std::lock_guard lock(count);
      if (!escaped)
        escaped = std::current_exception();
      abort = true;
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w)
    pool.emplace_back(work);
  for (auto& t : pool)
    t.join();
  if (escaped)
    std::rethrow_exception(escaped);
  if (const int signal = stop_signal())
    throw StopRequested(signal, fmt::format("{} of {} specimens finished, {} stopped where they "
                                            "resume (preparations saved a checkpoint); run the "
                                            "same command again to go on",
                                            done, total, stopped.load()));
  return failed;
}

// results.json, results.csv and the report of every specimen of the study prepared in this
// folder, by any run (so a study run series by series, or chain by chain on a cluster,
// accumulates), with the errors of those that failed. Returns the number of the plan's
// specimens that failed or are not finished.
int collect_results(const StudyPlan& plan, const StudyPlan& full, const fs::path& out,
                    double wall_time_s, int threads, int workers) {
  nlohmann::json results;
  results["study"] = plan.resolved;
  // A collection alone ran no specimen: its own seconds are not the study's.
  results["study"]["wall_time_s"] = wall_time_s > 0 ? nlohmann::json(wall_time_s) : nullptr;
  results["study"]["threads"] = threads;
  results["study"]["workers"] = workers;
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  results["study"]["created"] = stamp;
  StudyPlan reported = full;
  reported.chains.clear();
  std::erase_if(reported.specimens, [&](const SpecimenPlan& sp) {
    const fs::path dir = out / "specimens" / sp.id;
    return !fs::exists(dir / "summary.json") && !fs::exists(dir / failed_file);
  });
  const std::vector<io::ResultRow> rows = result_rows(reported, out);
  results["rows"] = io::to_json(rows);
  results["reference"] = to_json(full.reference);
  io::write_json(results, out / "results.json");
  io::write_results_csv(rows, out / "results.csv");
  build_report(out);
  int unfinished = 0;
  for (const auto& sp : plan.specimens)
    unfinished +=
        specimen_state(out / "specimens" / sp.id, sp.measurements).state != SpecimenState::finished;
  return unfinished;
}

} // namespace

namespace {

// One writer per folder: a chain task holds its chain's lock; a whole run (or --series) holds
// the study's and every chain's, so that it meets a cluster task running there too; --collect
// holds the study's.
std::vector<std::unique_ptr<io::FolderLock>> lock_folder(const fs::path& out, const StudyPlan& plan,
                                                         const StudyRunOptions& options,
                                                         StudyReporter& reporter) {
  std::vector<std::unique_ptr<io::FolderLock>> locks;
  const auto take = [&](const std::string& name) {
    std::string taken_over;
    locks.push_back(std::make_unique<io::FolderLock>(out / name, taken_over));
    if (!taken_over.empty())
      reporter.warning(fmt::format("{}: took over the lock of a run that stopped without "
                                   "releasing it ({})",
                                   (out / name).string(), taken_over));
  };
  const auto chain_lock = [](int k) { return fmt::format("chain-{}.lock", k); };
  if (options.chain) {
    take(chain_lock(*options.chain));
    return locks;
  }
  take("study.lock");
  if (!options.collect_only)
    for (int k = 0; k < static_cast<int>(plan.chains.size()); ++k)
      take(chain_lock(k));
  return locks;
}

} // namespace

StudyOutcome run_study(const std::string& study_file, const fs::path& out,
                       const StudyRunOptions& options, StudyReporter& reporter) {
  const auto start = std::chrono::steady_clock::now();
  StudyPlan plan = read_study(study_file);
  const StudyPlan full = plan;
  if (!options.series.empty())
    select_series(plan, options.series, "--series");
  if (options.chain &&
      (*options.chain < 0 || *options.chain >= static_cast<int>(plan.chains.size())))
    throw InputError("--chain", fmt::format("study '{}' has chains 0 to {}; got {}", plan.name,
                                            plan.chains.size() - 1, *options.chain));
  io::prepare_output_folder(out);
  const auto locks = lock_folder(out, plan, options, reporter);
  fs::create_directories(out / "specimens");
  StudyOutcome outcome;
  outcome.name = plan.name;
  outcome.collected_only = options.collect_only;
  const auto seconds_since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const int chains = static_cast<int>(plan.chains.size());

  if (options.chain) {
    // One cluster task: its chain's folders only, so that tasks never write the same file.
    const int threads = thread_count();
    set_blas_thread_count(threads);
    outcome.specimens = static_cast<int>(plan.chains[*options.chain].specimens.size());
    reporter.study_started({plan.name, outcome.specimens, chains, options.chain, 1, threads, out});
    outcome.failed = run_chains(plan, {*options.chain}, out, 1, threads,
                                options.checkpoint_interval_s, reporter);
    outcome.results_written = false;
    outcome.wall_time_s = seconds_since_start();
    return outcome;
  }
  outcome.specimens = static_cast<int>(plan.specimens.size());
  outcome.report = out / "report.html";
  io::write_json(plan.resolved, out / "study.json");
  write_plan(plan, out / "plan.json");
  // Several specimens at once, one thread each, beat two threads inside one specimen (the
  // per-step parallel regions of a few thousand clumps scale below 2x on two cores). Counted on
  // the whole study, so a specimen run with --series has the thread count (and so the bits) of a
  // full run.
  const int cores = thread_count();
  const int workers = std::max(1, std::min<int>(cores, static_cast<int>(full.chains.size())));
  const int threads_per_worker = std::max(1, cores / workers);
  int failed = 0;
  if (!options.collect_only) {
    set_blas_thread_count(threads_per_worker); // process-wide: once, before the workers start
    reporter.study_started(
        {plan.name, outcome.specimens, chains, std::nullopt, workers, threads_per_worker, out});
    failed = run_chains(plan, longest_first(plan), out, workers, threads_per_worker,
                        options.checkpoint_interval_s, reporter);
  }
  outcome.wall_time_s = seconds_since_start();
  const int unfinished = collect_results(
      plan, full, out, options.collect_only ? 0.0 : outcome.wall_time_s, cores, workers);
  outcome.failed = options.collect_only ? unfinished : failed;
  return outcome;
}

} // namespace g0lab::study
