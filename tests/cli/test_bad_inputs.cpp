// The command line on a corpus of bad inputs and corrupted files, as a user meets them: for each
// case the exit code (README: 2 bad input or usage, 3 run failure, 4 file error), a message that
// names the culprit, and an output folder left without a result file.
#include "../support/command_line.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;

using g0lab::test::Outcome;
using g0lab::test::run_g0lab;

const fs::path corpus = fs::temp_directory_path() / "g0lab_bad_inputs";

fs::path write(const std::string& name, const std::string& text) {
  fs::create_directories(corpus);
  std::ofstream(corpus / name) << text;
  return corpus / name;
}

// Files a run must not leave behind a refusal: any result or specimen.
bool holds_a_result(const fs::path& dir) {
  if (!fs::exists(dir))
    return false;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      return true;
  return false;
}

struct Case {
  std::string name;
  std::string command; // g0lab arguments; {in} is the input file, {out} the output folder
  std::string input;   // the file's text ("" for none)
  int code;
  std::string culprit; // what the message must name
};

std::string expand(std::string text, const fs::path& in, const fs::path& out) {
  for (const auto& [key, value] :
       {std::pair{std::string("{in}"), in.string()}, std::pair{std::string("{out}"), out.string()}})
    for (std::size_t at; (at = text.find(key)) != std::string::npos;)
      text.replace(at, key.size(), value);
  return text;
}

const std::string tiny_study = "[base.specimen]\nparticles = 60\n[[series]]\nsweep = \"base\"\n";

const std::vector<Case> input_cases = {
    // Specimen files.
    {"empty_specimen_file", "prepare {in} -o {out}", "", 2, "[specimen]"},
    {"unknown_key", "prepare {in} -o {out}", "[specimen]\nparticle = 10\n", 2, "specimen.particle"},
    {"negative_count", "prepare {in} -o {out}", "[specimen]\nparticles = -3\n", 2,
     "specimen.particles"},
    {"fractional_count", "prepare {in} -o {out}", "[specimen]\nparticles = 50.9\n", 2,
     "specimen.particles"},
    {"quoted_number", "prepare {in} -o {out}", "[specimen]\naspect_ratio = \"1.5\"\n", 2,
     "specimen.aspect_ratio"},
    {"impossible_aspect_ratio", "prepare {in} -o {out}", "[specimen]\naspect_ratio = 0.5\n", 2,
     "specimen.aspect_ratio"},
    {"units_in_value", "prepare {in} -o {out}",
     "[specimen]\n[preparation]\nconfining_pressure_kPa = \"500 kPa\"\n", 2,
     "preparation.confining_pressure_kPa"},
    {"negative_friction", "prepare {in} -o {out}", "[specimen]\n[preparation]\nfriction = -0.1\n",
     2, "preparation.friction"},
    {"unknown_method", "prepare {in} -o {out}", "[specimen]\n[preparation]\nmethod = \"magic\"\n",
     2, "preparation.method"},
    {"unstable_time_step", "prepare {in} -o {out}",
     "[specimen]\n[preparation]\ntimestep_fraction = 5\n", 2, "preparation.timestep_fraction"},
    {"impossible_poisson_ratio", "prepare {in} -o {out}",
     "[specimen]\n[material]\npoisson_ratio = 0.7\n", 2, "material.poisson_ratio"},
    {"negative_seed", "prepare {in} -o {out}", "[specimen]\nseed = -1\n", 2, "specimen.seed"},
    {"too_many_subspheres", "prepare {in} -o {out}", "[specimen]\nsubspheres = 100000000\n", 2,
     "specimen.subspheres"},
    {"more_than_memory", "prepare {in} -o {out}",
     "[specimen]\nparticles = 2000000\nsubspheres = 100\n", 2, "GB of memory"},
    {"short_sphere_row", "prepare {in} -o {out}", "[specimen]\ntemplate_spheres_mm = [[0, 0, 0]]\n",
     2, "specimen.template_spheres_mm"},
    {"unknown_section", "prepare {in} -o {out}", "[specimen]\n[specimens]\n", 2, "specimens"},
    {"toml_syntax", "prepare {in} -o {out}", "[specimen\n", 2, "line 1"},
    // Study files.
    {"study_without_series", "study {in} -o {out}", "[study]\nname = \"x\"\n", 2, "series"},
    {"unknown_sweep", "study {in} -o {out}", "[[series]]\nsweep = \"pressure\"\nvalues = [1]\n", 2,
     "series[0].sweep"},
    {"repeated_seed", "study {in} -o {out}", "[study]\nseeds = [1, 1]\n" + tiny_study, 2,
     "study.seeds"},
    {"fractional_seed", "study {in} -o {out}", "[study]\nseeds = [1.5]\n" + tiny_study, 2,
     "study.seeds"},
    {"fractional_particles_sweep", "study {in} -o {out}",
     "[[series]]\nsweep = \"particles\"\nvalues = [50.9]\n", 2, "series[0].values"},
    {"zero_holds", "study {in} -o {out}", "[probe]\nmax_holds = 0\n" + tiny_study, 2,
     "probe.max_holds"},
    {"rest_friction_not_below_the_probes", "study {in} -o {out}",
     "[probe]\nrest_friction = 0.5\n" + tiny_study, 2, "probe.rest_friction"},
    {"unknown_measurement", "study {in} -o {out}",
     "[study]\nmeasurements = [\"dynamic\"]\n" + tiny_study, 2, "study.measurements"},
    {"chain_out_of_range", "study {in} -o {out} --chain 7", tiny_study, 2, "--chain"},
    {"chain_and_collect", "study {in} -o {out} --chain 0 --collect", tiny_study, 2, "--collect"},
    // Command-line options.
    {"zero_threads", "--threads 0 study {in} -o {out}", tiny_study, 2, "--threads"},
    {"huge_threads", "--threads 1e400 study {in} -o {out}", tiny_study, 2, "--threads"},
    {"word_for_threads", "--threads many study {in} -o {out}", tiny_study, 2, "--threads"},
    {"unknown_subcommand", "simulate {in}", tiny_study, 2, "simulate"},
    {"unknown_option", "study {in} -o {out} --fast", tiny_study, 2, "--fast"},
    {"missing_study_file", "study {out}/none.toml -o {out}", "", 2, "none.toml"},
    {"negative_cpus", "submit {in} -o {out} --cpus-per-task 0 --dry-run", tiny_study, 2,
     "--cpus-per-task"},
    // Folders and files.
    {"unwritable_output", "study {in} -o /proc/g0lab", tiny_study, 4, "/proc/g0lab"},
    {"output_is_a_file", "study {in} -o {in}", tiny_study, 4, "is a file"},
    {"empty_output_name", "study {in} -o ''", tiny_study, 4, "empty name"},
    {"status_without_plan", "status " + corpus.string(), "", 4, "plan.json"},
};

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, StopsWithItsExitCodeAndNamesTheCulprit) {
  const Case& c = GetParam();
  const fs::path in = write(c.name + ".toml", c.input);
  const fs::path out = corpus / (c.name + "_out");
  fs::remove_all(out);
  const Outcome o = run_g0lab(expand(c.command, in, out));
  EXPECT_EQ(o.code, c.code) << o.output;
  EXPECT_NE(o.output.find(c.culprit), std::string::npos)
      << "the message does not name " << c.culprit << ":\n"
      << o.output;
  EXPECT_FALSE(holds_a_result(out)) << "a refused run left files in " << out;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(input_cases),
                         [](const auto& info) { return info.param.name; });

// A file that fails its checks after a real run: each kind that g0lab reads back, corrupted.
class CorruptedFile : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    fs::remove_all(specimen_dir());
    const fs::path in = write("good_" + std::to_string(getpid()) + ".toml",
                              "[specimen]\nparticles = 40\naspect_ratio = 1.0\n");
    ASSERT_EQ(
        run_g0lab("--threads 1 prepare " + in.string() + " -o " + specimen_dir().string()).code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(specimen_dir()); }
  // One per process: ctest runs the suite's tests in parallel processes, each preparing it.
  static fs::path specimen_dir() { return corpus / ("good_out_" + std::to_string(getpid())); }

  // A copy of the prepared folder with one byte of `file` flipped.
  static fs::path with_flipped_byte(const std::string& name, const std::string& file) {
    const fs::path copy = corpus / name;
    fs::remove_all(copy);
    fs::copy(specimen_dir(), copy, fs::copy_options::recursive);
    std::fstream f(copy / file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const auto size = static_cast<std::streamoff>(f.tellg());
    f.seekg(size / 2);
    char byte = 0;
    f.read(&byte, 1);
    byte = static_cast<char>(byte ^ 0x10);
    f.seekp(size / 2);
    f.write(&byte, 1);
    return copy;
  }
};

TEST_F(CorruptedFile, AFlippedBitInTheSpecimenStopsEveryCommandThatReadsIt) {
  const fs::path dir = with_flipped_byte("flipped_specimen", "specimen");
  for (const char* command : {"analyse", "probe", "stiffness"}) {
    const Outcome o = run_g0lab(std::string("--threads 1 ") + command + " " + dir.string());
    EXPECT_EQ(o.code, 4) << command << ": " << o.output;
    EXPECT_NE(o.output.find((dir / "specimen").string()), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("checksum"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(dir / "probe.json") || fs::exists(dir / "stiffness.json") ||
                 fs::exists(dir / "analysis.json"))
        << command << " wrote a result from a corrupted specimen";
  }
}

// A conditioning the specimen's friction does not allow is refused before the probe steps.
TEST_F(CorruptedFile, ARestFrictionAboveTheSpecimensIsRefusedBeforeTheProbe) {
  const Outcome o =
      run_g0lab("--threads 1 probe " + specimen_dir().string() + " --rest-friction 0.6");
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find("--rest-friction"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(specimen_dir() / "probe.json"));
}

TEST_F(CorruptedFile, ResultsWithoutRowsAreRefusedNamingTheFile) {
  const fs::path dir = corpus / "empty_results";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "results.json") << "{}";
  const Outcome o = run_g0lab("report " + dir.string());
  EXPECT_EQ(o.code, 4) << o.output;
  EXPECT_NE(o.output.find((dir / "results.json").string()), std::string::npos) << o.output;
  std::ofstream(dir / "results.json") << "{\"rows\": [";
  const Outcome truncated = run_g0lab("report " + dir.string());
  EXPECT_EQ(truncated.code, 4) << truncated.output;
  EXPECT_NE(truncated.output.find("not valid JSON"), std::string::npos) << truncated.output;
}

} // namespace
