// The study runner end to end on a two-specimen study: results, fits and figures consistent with
// the per-specimen JSON; a kill -9 in the middle loses nothing and recomputes nothing finished;
// malformed study files stop with the key.
#include "../support/command_line.hpp"
#include "../support/errors.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/study/study_plan.hpp"
#include "g0lab/study/study_runner.hpp"
#include "g0lab/study/study_status.hpp"
#include "g0lab/study/summary.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include <fmt/format.h>

namespace g0lab::study {
namespace {

namespace fs = std::filesystem;

// Everything a study reports, as it comes (a study of one worker: no locking needed).
struct RecordingReporter final : StudyReporter {
  std::map<std::string, int> rows, ended; // per task
  std::vector<std::string> warnings;
  std::vector<StudyStart> started;
  std::vector<SpecimenFinished> finished;
  void stage_row(const std::string& task, const HistoryRow&) override { ++rows[task]; }
  void task_done(const std::string& task) override { ++ended[task]; }
  void warning(const std::string& text) override { warnings.push_back(text); }
  void study_started(const StudyStart& s) override { started.push_back(s); }
  void specimen_finished(const SpecimenFinished& f) override { finished.push_back(f); }
};

// The failed (or, collecting, unfinished) specimens of a study run that tells nobody.
int failures_of_study(const std::string& file, const fs::path& out,
                      const StudyRunOptions& options = {}) {
  SilentStudyReporter quiet;
  return run_study(file, out, options, quiet).failed;
}

// Two sphere specimens of 120 clumps, a pressure chain 100 -> 200 kPa, probe and linear response.
const char* two_specimen_study = R"(
[study]
name = "two"
[base.specimen]
particles = 120
aspect_ratio = 1.0
seed = 3
[base.preparation]
friction = 0.0
[[series]]
name = "pressure"
sweep = "p0"
values = [200, 100]
)";

fs::path write_study(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("g0lab_study_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "study.toml") << text;
  return dir;
}

// A study of 60-clump frictionless sphere specimens measured by the linear solve alone (about a
// second each): its series, and extra lines for [study] and [base.preparation].
std::string linear_study(const std::string& series, const std::string& study_lines = "",
                         const std::string& preparation_lines = "") {
  return "[study]\nmeasurements = [\"linear\"]\n" + study_lines +
         "[base.specimen]\nparticles = 60\naspect_ratio = 1.0\n[base.preparation]\nfriction = "
         "0.0\n" +
         preparation_lines + series;
}

StudyRunOptions series_only(std::vector<std::string> series) {
  StudyRunOptions o;
  o.series = std::move(series);
  return o;
}

StudyRunOptions chain_only(int chain) {
  StudyRunOptions o;
  o.chain = chain;
  return o;
}

StudyRunOptions collect_only() {
  StudyRunOptions o;
  o.collect_only = true;
  return o;
}

std::map<std::string, fs::file_time_type> finished_files(const fs::path& out) {
  std::map<std::string, fs::file_time_type> times;
  for (const auto& e : fs::recursive_directory_iterator(out / "specimens"))
    if (e.is_regular_file())
      times[e.path().string()] = fs::last_write_time(e.path());
  return times;
}

TEST(StudyRunner, TwoSpecimenStudyEndToEndThenKilledAndResumed) {
  const fs::path dir = write_study("e2e", two_specimen_study);
  const fs::path out = dir / "out";
  const StudyPlan plan = read_study((dir / "study.toml").string());
  ASSERT_EQ(plan.specimens.size(), 2u);
  ASSERT_EQ(plan.chains.size(), 1u); // 100 kPa first, 200 kPa recompresses it
  EXPECT_EQ(plan.specimens[1].continues, plan.specimens[0].id);
  EXPECT_DOUBLE_EQ(plan.specimens[0].input.preparation.confining_pressure, 100e3);

  RecordingReporter reporter;
  const StudyOutcome outcome = run_study((dir / "study.toml").string(), out, {}, reporter);
  EXPECT_EQ(outcome.failed, 0);
  EXPECT_EQ(outcome.specimens, 2);
  EXPECT_EQ(outcome.report, out / "report.html");
  EXPECT_TRUE(outcome.results_written);
  // What the command line shows: the study's start, each specimen once in its chain's order with
  // the count, and the stages of each preparation and probe, each ended.
  ASSERT_EQ(reporter.started.size(), 1u);
  EXPECT_EQ(reporter.started[0].name, "two");
  EXPECT_EQ(reporter.started[0].specimens, 2);
  EXPECT_EQ(reporter.started[0].chains, 1);
  EXPECT_FALSE(reporter.started[0].chain);
  ASSERT_EQ(reporter.finished.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(reporter.finished[k].id, plan.specimens[k].id);
    EXPECT_EQ(reporter.finished[k].done, k + 1);
    EXPECT_EQ(reporter.finished[k].total, 2);
    EXPECT_EQ(reporter.finished[k].error, "");
  }
  EXPECT_EQ(reporter.finished[1].eta_s, 0.0);
  for (const std::string& task :
       {plan.specimens[0].id, plan.specimens[1].id, std::string("probe z")}) {
    EXPECT_GT(reporter.rows[task], 0) << task;
    EXPECT_EQ(reporter.ended[task], task == "probe z" ? 2 : 1) << task;
  }
  EXPECT_TRUE(reporter.warnings.empty()) << reporter.warnings.front();

  const auto results = io::read_json(out / "results.json");
  ASSERT_EQ(results["rows"].size(), 6u); // 2 specimens x (probe, linear, its elastic answer)
  for (const auto& row : results["rows"]) {
    const fs::path sdir = out / "specimens" / row["specimen"].get<std::string>();
    const auto summary = io::read_json(sdir / "summary.json");
    EXPECT_EQ(row["e0"], summary["e0"]);
    EXPECT_EQ(row["cn_sphere"], summary["cn_sphere"]);
    const auto m =
        io::read_json(sdir / (row["measurement"] == "probe" ? "probe.json" : "stiffness.json"));
    EXPECT_EQ(row["G0_MPa"], m[row["measurement"] == "elastic" ? "G0_elastic_MPa" : "G0_MPa"]);
    EXPECT_GT(row["G0_MPa"].get<double>(), 0.0);
    if (row["measurement"] == "probe") { // a dense specimen: a linear, small-strain response
      EXPECT_NEAR(m["linearity_deviation"].get<double>(),
                  std::abs(m["G0_secant_MPa"].get<double>() / m["G0_MPa"].get<double>() - 1),
                  1e-12);
      EXPECT_TRUE(m["small_strain"].get<bool>());
    } else { // the linear solve measured the state the probe started from
      EXPECT_EQ(m["state"], "probe_start");
      EXPECT_TRUE(fs::exists(sdir / "probe_start"));
    }
  }
  // The power law G0 = A p0^n through two points is exact.
  const auto& fit = results["fits"]["G0_vs_p0"]["dense"];
  ASSERT_TRUE(fit.contains("exponent")) << results["fits"].dump();
  EXPECT_GT(fit["exponent"].get<double>(), 0.2);
  for (const char* f :
       {"figures/g0_vs_p0.png", "figures/g0_vs_p0.svg", "report.html", "report.md", "results.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The report as a reader sees it in a browser (Debian's headless Chromium): every figure the
  // study drew loads, every internal link resolves, no browser error, the claims on the first
  // screen.
  int figures = 0;
  for (const auto& e : fs::directory_iterator(out / "figures"))
    figures += e.path().extension() == ".png";
  const test::Outcome browser =
      test::run_command("/usr/bin/python3 " G0LAB_SOURCE_DIR "/tests/plots/report_in_browser.py " +
                        (out / "report.html").string() + " --figures " + std::to_string(figures));
  EXPECT_EQ(browser.code, 0) << browser.output;

  // kill -9 a fresh run as soon as its first specimen is prepared (its measurements and the
  // second specimen still to come), then resume.
  const fs::path out2 = dir / "out2";
  const std::string first = (out2 / "specimens" / plan.specimens[0].id / "specimen").string();
  const std::string cmd = "(" G0LAB_BINARY " --threads 1 study " + (dir / "study.toml").string() +
                          " -o " + out2.string() + " >/dev/null 2>&1 & pid=$!; while [ ! -f " +
                          first + " ]; do sleep 0.01; done; kill -9 $pid; wait $pid)";
  std::system(cmd.c_str());
  ASSERT_TRUE(fs::exists(first));
  ASSERT_FALSE(fs::exists(out2 / "results.json")) << "the run finished before it was killed";
  const auto before = finished_files(out2);
  ASSERT_EQ(failures_of_study((dir / "study.toml").string(), out2), 0);
  const auto after = finished_files(out2);
  for (const auto& [file, time] : before) {
    if (file.find(plan.specimens[0].id) != std::string::npos &&
        file.find(".tmp") == std::string::npos && fs::exists(file)) {
      EXPECT_EQ(after.at(file), time) << file << " was recomputed";
    }
  }
  EXPECT_EQ(io::read_json(out2 / "results.json")["rows"].size(), 6u);
  fs::remove_all(dir);
}

// A finished probe is kept by the next run of the same study and redone when its options change:
// other gamma levels, or a conditioning.
TEST(StudyRunner, AProbeIsRedoneOnlyWhenItsOptionsChange) {
  const std::string study = "[study]\nmeasurements = [\"probe\"]\n[base.specimen]\nparticles = "
                            "60\naspect_ratio = 1.0\n[base.preparation]\nfriction = 0.5\n";
  const std::string series = "[[series]]\nname = \"one\"\nsweep = \"base\"\n";
  const fs::path dir = write_study("probe_options", study + "[probe]\ngamma = [1e-6]\n" + series);
  const fs::path out = dir / "out";
  ASSERT_EQ(failures_of_study((dir / "study.toml").string(), out), 0);
  const fs::path probe =
      out / "specimens" / read_study((dir / "study.toml").string()).specimens[0].id / "probe.json";
  const auto first = fs::last_write_time(probe);
  ASSERT_EQ(failures_of_study((dir / "study.toml").string(), out), 0);
  EXPECT_EQ(fs::last_write_time(probe), first) << "the same probe was redone";
  std::ofstream(dir / "study.toml") << study + "[probe]\ngamma = [1e-7, 1e-6]\n" + series;
  ASSERT_EQ(failures_of_study((dir / "study.toml").string(), out), 0);
  EXPECT_EQ(io::read_json(probe)["levels"].size(), 2u);
  const auto second = fs::last_write_time(probe);
  std::ofstream(dir / "study.toml")
      << study + "[probe]\ngamma = [1e-7, 1e-6]\nunload_reload = 0.01\nconditioning_steps = 500\n" +
             series;
  ASSERT_EQ(failures_of_study((dir / "study.toml").string(), out), 0);
  EXPECT_NE(fs::last_write_time(probe), second);
  EXPECT_EQ(io::read_json(probe)["conditioning"]["unload_fraction"], 0.01);
  // The rows describe the state the probe started from beside the prepared one.
  const auto row = io::read_json(out / "results.json")["rows"][0];
  EXPECT_EQ(row["cn_particle_start"], io::read_json(probe)["microstructure_start"]["cn_particle"]);
  EXPECT_EQ(row["limit_state"], "probe_start");
  fs::remove_all(dir);
}

std::string rejected_key(const std::string& text) {
  const fs::path dir = write_study("bad", text);
  try {
    read_study((dir / "study.toml").string());
  } catch (const InputError& e) {
    return e.key();
  }
  return "";
}

// A study run series by series: each run measures only its series, and the results of the
// folder accumulate (the second run's results still hold the first run's row).
TEST(StudyRunner, SeriesRunOneByOneAccumulateInOneFolder) {
  const fs::path dir = write_study("by_series", linear_study(R"(
[[series]]
name = "one"
sweep = "seed"
values = [1]
[[series]]
name = "two"
sweep = "seed"
values = [2]
)"));
  const fs::path out = dir / "out";
  const std::string study = (dir / "study.toml").string();
  ASSERT_EQ(failures_of_study(study, out, series_only({"one"})), 0);
  EXPECT_EQ(io::read_json(out / "results.json")["rows"].size(), 2u); // linear and elastic
  ASSERT_EQ(failures_of_study(study, out, series_only({"two"})), 0);
  const auto rows = io::read_json(out / "results.json")["rows"];
  ASSERT_EQ(rows.size(), 4u);
  std::set<std::string> series;
  for (const auto& row : rows) {
    series.insert(row["series"].get<std::string>());
    EXPECT_GT(row["G0_MPa"].get<double>(), 0.0);
  }
  EXPECT_EQ(series, (std::set<std::string>{"one", "two"}));
}

TEST(StudyPlan, MalformedStudiesNameTheKey) {
  EXPECT_EQ(rejected_key("[study]\nname = \"x\"\n"), "series");
  EXPECT_EQ(rejected_key("[[series]]\nsweep = \"pressure\"\nvalues = [1]\n"), "series[0].sweep");
  EXPECT_EQ(rejected_key("[[series]]\nsweep = \"p0\"\n"), "series[0].values");
  EXPECT_EQ(rejected_key("[[series]]\nsweep = \"p0\"\nvalues = [100]\nvalue = 3\n"),
            "series[0].value");
  EXPECT_EQ(rejected_key("[[series]]\nsweep = \"p0\"\nvalues = [\"100 kPa\"]\n"),
            "series[0].values");
  EXPECT_EQ(rejected_key("[base.specimen]\nparticles = -3\n[[series]]\nsweep = \"base\"\n"),
            "base.specimen.particles");
  EXPECT_EQ(rejected_key("[study]\nmeasurements = [\"dynamic\"]\n[[series]]\nsweep = \"base\"\n"),
            "study.measurements");
  EXPECT_EQ(rejected_key("[probes]\n[[series]]\nsweep = \"base\"\n"), "probes");
  EXPECT_EQ(rejected_key("[probe]\nmax_holds = 0\n[[series]]\nsweep = \"base\"\n"),
            "probe.max_holds");
  // The rest friction must lie below the probe friction of every specimen (0.5 by default).
  EXPECT_EQ(rejected_key("[probe]\nrest_friction = 0.5\n[[series]]\nsweep = \"base\"\n"),
            "probe.rest_friction");
  EXPECT_EQ(rejected_key("[probe]\nunload_reload = 0.5\n[[series]]\nsweep = \"base\"\n"),
            "probe.unload_reload");
  EXPECT_EQ(rejected_key("[stiffness]\npath_steps = -1\n[[series]]\nsweep = \"base\"\n"),
            "stiffness.path_steps");
  EXPECT_EQ(rejected_key("[stiffness]\npath_steps = 1\n[[series]]\nsweep = \"base\"\n"),
            "stiffness.path_steps");
  EXPECT_EQ(rejected_key("[stiffness]\nprestress = \"yes\"\n[[series]]\nsweep = \"base\"\n"),
            "stiffness.prestress");
  EXPECT_EQ(rejected_key("[study]\nseeds = [1, 1]\n[[series]]\nsweep = \"base\"\n"), "study.seeds");
  EXPECT_EQ(rejected_key("[study]\nseeds = [1.5]\n[[series]]\nsweep = \"base\"\n"), "study.seeds");
  EXPECT_EQ(rejected_key("[[series]]\nsweep = \"seed\"\nvalues = [1]\nseeds = [2]\n"),
            "series[0].seeds");
  EXPECT_EQ(rejected_key("[[series]]\nsweep = \"particles\"\nvalues = [50.9]\n"),
            "series[0].values");
  EXPECT_EQ(rejected_key("[study\n"),
            (fs::temp_directory_path() / "g0lab_study_bad" / "study.toml").string());
}

TEST(StudyPlan, SeedsRepeatEverySpecimenAndEveryPressureChain) {
  const fs::path dir = write_study("seeds", R"(
[study]
seeds = [4, 7]
[base.specimen]
particles = 50
seed = 4
[[series]]
name = "pressure"
sweep = "p0"
values = [100, 200]
[[series]]
name = "shape"
sweep = "aspect_ratio"
values = [1.5]
seeds = [7, 8, 9]
[[series]]
name = "scatter"
sweep = "seed"
values = [4, 5]
)");
  const StudyPlan plan = read_study((dir / "study.toml").string());
  // pressure: seeds 4 and 7 at 100 and 200 kPa; shape: its own seeds 7, 8, 9 at 500 kPa; scatter:
  // its values, seeds 4 and 5 (a seed sweep is not repeated over the study's seeds).
  std::map<std::uint64_t, int> per_seed;
  for (const auto& sp : plan.specimens)
    ++per_seed[sp.input.specimen.generation.seed];
  EXPECT_EQ(per_seed, (std::map<std::uint64_t, int>{{4, 3}, {5, 1}, {7, 3}, {8, 1}, {9, 1}}));
  // One chain per seed of the pressure series, recompressing that seed's specimen.
  int chains_of_two = 0;
  for (const auto& chain : plan.chains)
    if (chain.specimens.size() == 2) {
      ++chains_of_two;
      const auto& first = plan.specimens[chain.specimens[0]];
      const auto& second = plan.specimens[chain.specimens[1]];
      EXPECT_EQ(second.continues, first.id);
      EXPECT_EQ(first.input.specimen.generation.seed, second.input.specimen.generation.seed);
    }
  EXPECT_EQ(chains_of_two, 2);
  // With seeds = [4], the base seed, a study plans the folders of a study without seeds.
  const fs::path one = write_study("seeds_one", "[study]\nseeds = [1]\n" +
                                                    std::string("[[series]]\nsweep = \"base\"\n"));
  const fs::path none = write_study("seeds_none", "[[series]]\nsweep = \"base\"\n");
  EXPECT_EQ(read_study((one / "study.toml").string()).specimens[0].id,
            read_study((none / "study.toml").string()).specimens[0].id);
}

// Two seeds end to end: a folder per realization, a row per realization, aggregates over the
// seeds in summary.csv and results.json, and the report's summary and claims sections.
TEST(StudyRunner, TwoSeedsGiveRowsSummaryAndClaims) {
  const fs::path dir = write_study("two_seeds", linear_study(R"(
[[series]]
name = "pressure"
sweep = "p0"
values = [100, 200]
)",
                                                             "seeds = [1, 2]\n"));
  const fs::path out = dir / "out";
  ASSERT_EQ(failures_of_study((dir / "study.toml").string(), out), 0);
  const auto results = io::read_json(out / "results.json");
  ASSERT_EQ(results["rows"].size(), 8u); // 2 seeds x 2 pressures x (linear, elastic)
  std::map<double, std::set<int>> seeds_at;
  for (const auto& row : results["rows"]) {
    seeds_at[row["p0_kPa"].get<double>()].insert(row["seed"].get<int>());
    EXPECT_TRUE(fs::exists(out / "specimens" / row["specimen"].get<std::string>() / "specimen"));
  }
  EXPECT_EQ(seeds_at, (std::map<double, std::set<int>>{{100, {1, 2}}, {200, {1, 2}}}));
  const auto& summary = results["summary"];
  ASSERT_EQ(summary.size(), 4u);
  for (const auto& c : summary) {
    EXPECT_EQ(c["realizations"], 2);
    const auto& g0 = c["statistics"]["G0_MPa"];
    EXPECT_EQ(g0["n"], 2);
    double a = 0, b = 0;
    for (const auto& row : results["rows"])
      if (row["p0_kPa"] == c["value"] && row["measurement"] == c["measurement"])
        (row["seed"] == 1 ? a : b) = row["G0_MPa"].get<double>();
    EXPECT_NEAR(g0["mean"].get<double>(), (a + b) / 2, 1e-9 * a);
    EXPECT_NEAR(g0["std"].get<double>(), std::abs(a - b) / std::sqrt(2.0), 1e-9 * a);
  }
  EXPECT_EQ(results["claims"].size(), 11u);
  EXPECT_EQ(results["claims"][0]["id"], "1");
  std::ifstream summary_csv(out / "summary.csv");
  std::string header, line;
  std::getline(summary_csv, header);
  int lines = 0;
  while (std::getline(summary_csv, line))
    ++lines;
  EXPECT_EQ(lines, 4);
  std::ifstream report(out / "report.md");
  const std::string md((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("## Summary over seeds"), std::string::npos);
  EXPECT_NE(md.find("## Claims of the reference study"), std::string::npos);
  fs::remove_all(dir);
}

// A failed specimen leaves its message in its folder: `g0lab status` and the collected results
// show it, a chain run alone (a cluster task) writes no results, and a collection runs nothing.
TEST(StudyRunner, FailuresChainsAndCollectionThroughTheFolders) {
  const fs::path dir = write_study("status", linear_study(R"(
[[series]]
name = "ok"
sweep = "seed"
values = [1]
[[series]]
name = "loose"
sweep = "friction"
values = [0.5]
)"));
  const std::string study = (dir / "study.toml").string();
  const fs::path out = dir / "out";
  EXPECT_EQ(test::message_of<InputError>([&] { failures_of_study(study, out, chain_only(2)); }),
            "--chain: study 'study' has chains 0 to 1; got 2");
  EXPECT_NE(test::message_of<RunError>([&] { study_status(out); }).find("plan.json does not exist"),
            std::string::npos);
  ASSERT_EQ(failures_of_study(study, out, chain_only(0)), 0);
  EXPECT_FALSE(fs::exists(out / "results.json")); // a task collects nothing
  // The collection of a half-run study: one specimen finished, one not started.
  EXPECT_EQ(failures_of_study(study, out, collect_only()), 1);
  StudyStatus st = study_status(out);
  EXPECT_EQ(st.count(SpecimenState::finished), 1);
  EXPECT_EQ(st.count(SpecimenState::not_started), 1);
  EXPECT_EQ(io::read_json(out / "results.json")["rows"].size(), 2u); // linear and elastic
  // A failure record goes when a run takes the specimen up again.
  const fs::path finished = out / "specimens" / st.specimens[0].id;
  io::write_json({{"error", "an earlier failure"}}, finished / failed_file);
  EXPECT_EQ(study_status(out).specimens[0].state, SpecimenState::failed);
  ASSERT_EQ(failures_of_study(study, out, chain_only(0)), 0);
  EXPECT_FALSE(fs::exists(finished / failed_file));
  EXPECT_EQ(study_status(out).specimens[0].state, SpecimenState::finished);
}

TEST(StudyRunner, AFailedSpecimenKeepsItsMessageInItsFolder) {
  const fs::path dir = write_study("failed", linear_study(R"(
[[series]]
name = "starved"
sweep = "base"
)",
                                                          "", "max_steps = 50\n"));
  const std::string study = (dir / "study.toml").string();
  const fs::path out = dir / "out";
  ASSERT_EQ(failures_of_study(study, out), 1);
  const StudyStatus st = study_status(out);
  ASSERT_EQ(st.specimens.size(), 1u);
  EXPECT_EQ(st.specimens[0].state, SpecimenState::failed);
  EXPECT_FALSE(st.specimens[0].detail.empty());
  const auto rows = io::read_json(out / "results.json")["rows"];
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["error"], st.specimens[0].detail);
  EXPECT_NE(status_text(st).find("failed"), std::string::npos);
  EXPECT_EQ(status_json(st)["counts"]["failed"], 1);
}

// 50-clump specimens: a shape series (AR 1.5 and 2.0) and a deposition series at 0 degrees that
// shares the AR 1.5 random specimen.
const std::string shape_and_deposition = R"(
[base.specimen]
particles = 50
[[series]]
name = "shape"
sweep = "aspect_ratio"
values = [1.5, 2.0]
[[series]]
name = "deposition"
sweep = "deposition_angle"
values = [0]
)";

TEST(StudyPlan, SharedSpecimensArePreparedOnce) {
  const fs::path dir =
      write_study("shared", shape_and_deposition + "densities = [\"dense\", \"loose\"]\n");
  const StudyPlan plan = read_study((dir / "study.toml").string());
  // shape: AR 1.5 and 2.0 dense random; deposition: 0 deg dense and loose, plus random dense
  // (the AR 1.5 shape specimen again) and random loose.
  EXPECT_EQ(plan.specimens.size(), 5u);
  int rows = 0;
  for (const auto& sp : plan.specimens)
    rows += static_cast<int>(sp.rows.size());
  EXPECT_EQ(rows, 6);
}

// A boundary sweep: the same specimen between walls and in a periodic cell, two folders, the
// rows telling them apart and the summary labelling them by name.
TEST(StudyPlan, ABoundarySweepPutsOneSpecimenBetweenWallsAndInACell) {
  const fs::path dir = write_study("boundary", R"(
[[series]]
name = "boundary"
sweep = "boundary"
values = ["walls", "periodic"]
)");
  const StudyPlan plan = read_study((dir / "study.toml").string());
  ASSERT_EQ(plan.specimens.size(), 2u);
  EXPECT_FALSE(plan.specimens[0].input.specimen.generation.periodic);
  EXPECT_TRUE(plan.specimens[1].input.specimen.generation.periodic);
  EXPECT_EQ(plan.specimens[1].id.find("-periodic-") != std::string::npos, true);
  EXPECT_EQ(plan.specimens[0].id.find("periodic"), std::string::npos);
  io::ResultRow walls, cell;
  walls.sweep = cell.sweep = "boundary";
  walls.g0_mpa = cell.g0_mpa = 100.0;
  cell.periodic = true;
  const nlohmann::json summary = summary_json(summarise({walls, cell}));
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary[0]["label"], "walls");
  EXPECT_EQ(summary[1]["label"], "periodic");
  EXPECT_EQ(rejected_key("[[series]]\nsweep = \"boundary\"\nvalues = [\"box\"]\n"),
            "series[0].values");
}

TEST(StudyPlan, SelectedSeriesKeepTheirSpecimensAndWholePressureChains) {
  const fs::path dir = write_study("select", R"(
[stiffness]
path_steps = 10
prestress = true
)" + shape_and_deposition + R"(
[[series]]
name = "pressure"
sweep = "p0"
values = [100, 200, 500]
)");
  const StudyPlan full = read_study((dir / "study.toml").string());
  EXPECT_EQ(full.stiffness.path_steps, 10);
  EXPECT_TRUE(full.stiffness.prestress);
  StudyPlan shape = full;
  select_series(shape, {"shape"}, "--series");
  // AR 1.5 and 2.0; the AR 1.5 specimen is also deposition's random one, but only its shape
  // row stays.
  ASSERT_EQ(shape.specimens.size(), 2u);
  EXPECT_EQ(shape.chains.size(), 2u);
  for (const auto& sp : shape.specimens) {
    ASSERT_EQ(sp.rows.size(), 1u);
    EXPECT_EQ(sp.rows[0].series, "shape");
    // Same folder as in the full study, so a later full run reuses it.
    EXPECT_TRUE(std::any_of(full.specimens.begin(), full.specimens.end(),
                            [&](const SpecimenPlan& f) { return f.id == sp.id; }));
  }
  StudyPlan pressure = full;
  select_series(pressure, {"pressure"}, "--series");
  ASSERT_EQ(pressure.chains.size(), 1u);
  ASSERT_EQ(pressure.chains[0].specimens.size(), 3u);
  EXPECT_EQ(pressure.specimens[pressure.chains[0].specimens[1]].continues,
            pressure.specimens[pressure.chains[0].specimens[0]].id);
  StudyPlan wrong = full;
  try {
    select_series(wrong, {"shapes"}, "--series");
    FAIL() << "an unknown series was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "--series");
    EXPECT_NE(std::string(e.what()).find("it has: deposition, pressure, shape"), std::string::npos)
        << e.what();
  }
}

} // namespace
} // namespace g0lab::study

namespace g0lab::study {
namespace {

// The fits, the summary and the claims leave out a row that is not a small-strain elastic
// response (its "not_elastic" reason) unless the study keeps it: four dense rows on
// G0 = 20 p0^0.5 and an outlier that would pull the exponent.
TEST(StudyRunner, RowsThatAreNotElasticStayOutOfTheFitsUnlessTheStudyKeepsThem) {
  const fs::path dir = fs::temp_directory_path() / "g0lab_test_not_elastic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const bool keep : {false, true}) {
    nlohmann::json rows = nlohmann::json::array();
    for (const double p0 : {100.0, 200.0, 500.0, 1000.0, 300.0}) {
      const bool outlier = p0 == 300.0;
      rows.push_back({{"specimen", fmt::format("s{}", p0)},
                      {"series", "pressure"},
                      {"sweep", "p0"},
                      {"density", "dense"},
                      {"measurement", "probe"},
                      {"p0_kPa", p0},
                      {"seed", 1},
                      {"G0_MPa", outlier ? 900.0 : 20.0 * std::sqrt(p0)},
                      {"nu0", outlier ? -0.4 : 0.1},
                      {"not_elastic",
                       outlier ? nlohmann::json("negative nu0 (-0.4)") : nlohmann::json(nullptr)}});
    }
    io::write_json({{"study", {{"name", "flags"}, {"include_not_elastic", keep}}}, {"rows", rows}},
                   dir / "results.json");
    build_report(dir);
    const nlohmann::json results = io::read_json(dir / "results.json");
    const nlohmann::json& fit = results.at("fits").at("G0_vs_p0").at("dense");
    EXPECT_EQ(fit.at("points").get<int>(), keep ? 5 : 4);
    if (!keep)
      EXPECT_NEAR(fit.at("exponent").get<double>(), 0.5, 1e-12);
    else
      EXPECT_GT(std::abs(fit.at("exponent").get<double>() - 0.5), 0.01);
    EXPECT_EQ(results.at("rows").size(), 5u); // every row stays in the file
  }
  fs::remove_all(dir);
}

} // namespace
} // namespace g0lab::study
