// Typed, validated reading of one TOML table. Every value is checked once here, with the
// dotted key and the fix in the message; keys nobody asked for are errors (typos must not be
// silently ignored).
#pragma once

#include "g0lab/core/error.hpp"

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <toml++/toml.h>
#include <vector>

namespace g0lab::io {

class TableReader {
public:
  // `table` may be null (section absent: every key takes its default).
  TableReader(const toml::table* table, std::string section);

  // A number in [lo, hi]; `unit` is named in messages ("kPa", "" for dimensionless).
  double number(const std::string& key, double fallback, double lo, double hi,
                const std::string& unit = "");
  std::optional<double> optional_number(const std::string& key, double lo, double hi,
                                        const std::string& unit = "");
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi);
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed);
  std::string text(const std::string& key, const std::string& fallback);
  // An array of strings, each one of `allowed`.
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback,
                                   const std::vector<std::string>& allowed);
  // An array of numbers in [lo, hi] (a single number is taken as a list of one).
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                              double lo, double hi, const std::string& unit = "");
  // An array of distinct whole numbers in [lo, hi] (a single one is taken as a list of one).
  std::vector<std::int64_t> integers(const std::string& key,
                                     const std::vector<std::int64_t>& fallback, std::int64_t lo,
                                     std::int64_t hi);
  bool flag(const std::string& key, bool fallback);
  // An array of arrays of numbers, each of `width` entries (e.g. sphere lists [x, y, z, r]).
  std::vector<std::vector<double>> rows(const std::string& key, std::size_t width);
  bool has(const std::string& key) const;
  // Throws for any key of the table that was never read.
  void finish() const;

  std::string dotted(const std::string& key) const { return section_ + "." + key; }

private:
  const toml::node* get(const std::string& key);
  const toml::table* table_;
  std::string section_;
  std::set<std::string> read_;
};

// Parses a whole TOML file; syntax errors name the line and column.
toml::table parse_toml_file(const std::string& path);

// Throws InputError for top-level sections outside `allowed`.
void check_sections(const toml::table& root, const std::vector<std::string>& allowed,
                    const std::string& file);

} // namespace g0lab::io
