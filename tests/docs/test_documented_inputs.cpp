// The input files a user copies from the documents and the shipped studies: each one is read by
// the same readers as a run, so a key renamed in the code (or mistyped in a document) fails here.
// docs/input.md claims to list every specimen key with its default: its specimen file must
// resolve to exactly what an empty file does.
#include "g0lab/core/error.hpp"
#include "g0lab/io/prepare_input.hpp"
#include "g0lab/io/toml_reader.hpp"
#include "g0lab/study/study_plan.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace g0lab {
namespace {

namespace fs = std::filesystem;

const fs::path source = G0LAB_SOURCE_DIR;

std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The ```toml blocks of a Markdown file, in order.
std::vector<std::string> toml_blocks(const fs::path& markdown) {
  std::vector<std::string> blocks;
  std::istringstream in(text_of(markdown));
  std::string line, block;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside && line == "```toml") {
      inside = true;
      block.clear();
    } else if (inside && line == "```") {
      inside = false;
      blocks.push_back(block);
    } else if (inside) {
      block += line + "\n";
    }
  }
  EXPECT_FALSE(inside) << markdown << " ends inside a toml block";
  return blocks;
}

bool is_study(const std::string& text) {
  return text.find("[study]") != std::string::npos;
}

// Reads a study file's text as `g0lab study` does; the error's key and message where it fails.
std::string study_error(const std::string& text) {
  const fs::path file =
      fs::temp_directory_path() / ("g0lab_doc_study_" + std::to_string(getpid()) + ".toml");
  std::ofstream(file) << text;
  std::string error;
  try {
    study::read_study(file.string());
  } catch (const InputError& e) {
    error = e.key() + ": " + e.what();
  } catch (const std::exception& e) {
    error = e.what();
  }
  fs::remove(file);
  return error;
}

std::string specimen_error(const std::string& text) {
  try {
    io::read_prepare_input(toml::parse(text));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(DocumentedInputs, EveryTomlBlockOfTheReadmeAndTheInputReferenceIsAccepted) {
  int specimens = 0, studies = 0;
  for (const char* doc : {"README.md", "docs/input.md"})
    for (const std::string& block : toml_blocks(source / doc)) {
      if (is_study(block)) {
        ++studies;
        EXPECT_EQ(study_error(block), "") << doc << ":\n" << block;
      } else {
        ++specimens;
        EXPECT_EQ(specimen_error(block), "") << doc << ":\n" << block;
      }
    }
  EXPECT_EQ(specimens, 2); // one in each document
  EXPECT_EQ(studies, 2);
}

TEST(DocumentedInputs, TheInputReferenceListsTheDefaults) {
  const auto blocks = toml_blocks(source / "docs/input.md");
  ASSERT_FALSE(blocks.empty());
  ASSERT_FALSE(is_study(blocks.front()));
  const auto documented = io::to_json(io::read_prepare_input(toml::parse(blocks.front())));
  const auto defaults = io::to_json(io::read_prepare_input(toml::parse("")));
  EXPECT_EQ(documented, defaults) << nlohmann::json::diff(defaults, documented).dump(1);
  // A default left out would still resolve alike: every resolved key is written out.
  for (const auto& [section, keys] : defaults.items())
    for (const auto& [key, value] : keys.items())
      EXPECT_NE(blocks.front().find(key + " ="), std::string::npos)
          << section << "." << key << " is not in docs/input.md";
}

TEST(DocumentedInputs, EveryShippedStudyFileIsAccepted) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(source / "studies")) {
    if (entry.path().extension() != ".toml")
      continue;
    ++files;
    const std::string text = text_of(entry.path());
    EXPECT_EQ(is_study(text) ? study_error(text) : specimen_error(text), "") << entry.path();
  }
  EXPECT_GE(files, 5);
}

} // namespace
} // namespace g0lab
