#include "g0lab/study/measure_jobs.hpp"

#include "g0lab/core/axes.hpp"
#include "g0lab/core/error.hpp"
#include "g0lab/core/parallel.hpp"
#include "g0lab/io/measurement_files.hpp"
#include "g0lab/io/preparation_file.hpp"
#include "g0lab/io/prepare_input.hpp"
#include "g0lab/io/results.hpp"
#include "g0lab/io/specimen_file.hpp"
#include "g0lab/io/stiffness_file.hpp"
#include "g0lab/protocol/probe.hpp"

#include <cmath>
#include <fmt/format.h>

namespace g0lab::study {

namespace {

// Settings the preparation used, as the probe must step the specimen the same way.
ProbeSettings probe_settings(const std::filesystem::path& dir, const ProbeOptions& o) {
  const io::StoredPreparation prepared = io::read_preparation_file(dir / "summary.json");
  const io::StoredStepping stepping = io::read_stepping(dir / "input.json");
  ProbeSettings p;
  p.axis = o.axis;
  p.shear = o.shear;
  p.strain_rate = o.strain_rate;
  p.max_holds = o.max_holds;
  p.probe_creeping = o.probe_creeping;
  p.gamma_levels = o.gamma_levels;
  p.confining_pressure = prepared.confining_pressure;
  p.time_step = prepared.time_step;
  p.skin = stepping.skin;
  p.servo.gain = stepping.servo_gain;
  p.servo.max_strain_rate = stepping.max_strain_rate;
  p.servo.approach_strain_rate = p.servo.max_strain_rate; // no approach phase in a probe
  p.conditioning = o.conditioning;
  return p;
}

} // namespace

AnalysisReport analyse_directory(const std::filesystem::path& dir) {
  const Specimen s = io::load_specimen(dir / "specimen");
  AnalysisReport a;
  a.prepared = measure_microstructure(s, io::read_stepping(dir / "input.json").skin);
  a.clumps = s.clumps.size();
  a.subspheres = s.spheres.size();
  io::write_json(io::to_json(a), dir / "analysis.json");
  return a;
}

ProbeReport probe_directory(const std::filesystem::path& dir, const ProbeOptions& o,
                            Reporter& reporter) {
  if (o.axis < 0 || o.axis > 2)
    throw InputError("--axis", "must be x, y or z");
  if (!(o.strain_rate > 0.0))
    throw InputError("--strain-rate", "must be positive");
  for (double g : o.gamma_levels)
    if (!(g > 0.0 && g < 1e-2))
      throw InputError("--gamma", "levels must be in (0, 1e-2)");
  ProbeReport report;
  report.settings = probe_settings(dir, o);
  const ProbeSettings& settings = report.settings;
  const std::string name =
      o.shear ? fmt::format("shear_{}{}", axis_name((*o.shear)[0]), axis_name((*o.shear)[1]))
              : std::string(axis_name(o.axis));
  const std::string task = fmt::format("probe {}", name);
  const auto sink = [&](const HistoryRow& row) { reporter.stage_row(task, row); };

  Specimen s = io::load_specimen(dir / "specimen");
  check_conditioning(settings.conditioning, s.material.friction);
  report.prepared = measure_microstructure(s, settings.skin);
  // The held state (the same for every axis; the rate sets the creep limit) is what the linear
  // solve measures, and where the mobilised friction matters: the contacts the probe starts from.
  report.result = run_probe(s, settings, sink, [&](const Specimen& held) {
    io::save_specimen(held, dir / "probe_start");
    report.start = measure_microstructure(held, settings.skin);
  });
  reporter.task_done(task);
  const ProbeResult& r = report.result;
  const LevelResult& last = report.answer();
  report.linearity_deviation = std::abs(last.g0_secant / last.g0 - 1.0);
  report.small_strain = report.linearity_deviation <= o.linearity_tolerance;
  report.threads = thread_count();
  if (!report.small_strain)
    reporter.warning(fmt::format(
        "the secant G0 differs from the least-squares G0 by {:.1f} % (> {:.0f} %) with {:.0f} % "
        "of the contacts sliding: this is not a small-strain response; check the specimen's "
        "stability or probe to a smaller --gamma",
        100 * report.linearity_deviation, 100 * o.linearity_tolerance,
        100 * r.max_sliding_fraction));
  if (o.check_rate) {
    ProbeSettings half = settings;
    half.strain_rate *= 0.5;
    Specimen again = io::load_specimen(dir / "specimen");
    const ProbeResult slow = run_probe(again, half, sink);
    reporter.task_done(task);
    RateCheck& check = report.rate_check.emplace();
    check.half_rate = slow.levels.back();
    check.relative_change = std::abs(check.half_rate.g0 - last.g0) / last.g0;
    check.quasi_static = check.relative_change <= o.rate_tolerance;
    if (!check.quasi_static)
      reporter.warning(fmt::format("halving the probe rate changed G0 by {:.2f} % (> {:.1f} %): "
                                   "the probe is not quasi-static; lower --strain-rate",
                                   100 * check.relative_change, 100 * o.rate_tolerance));
  }
  const std::string suffix = o.axis == 2 && !o.shear ? "" : "_" + name;
  io::write_probe_csv(r, dir / ("probe" + suffix + ".csv"), o.shear.has_value());
  io::write_json(io::to_json(report), dir / ("probe" + suffix + ".json"));
  return report;
}

std::string stiffness_state(const std::filesystem::path& dir) {
  return std::filesystem::exists(dir / "probe_start") ? "probe_start" : "specimen";
}

linear::StiffnessReport stiffness_of_directory(const std::filesystem::path& dir,
                                               const linear::StiffnessOptions& options) {
  const std::string state = stiffness_state(dir);
  const linear::StiffnessReport report =
      linear::stiffness_report(io::load_specimen(dir / state), options);
  if (report.tensor)
    io::write_tensor_file(*report.tensor, state, options.strain, dir / "tensor.json");
  io::write_stiffness_file(report, state, dir / "stiffness.json");
  return report;
}

} // namespace g0lab::study
