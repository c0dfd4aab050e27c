#include "g0lab/io/toml_reader.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace g0lab::io {

TableReader::TableReader(const toml::table* table, std::string section)
    : table_(table), section_(std::move(section)) {}

const toml::node* TableReader::get(const std::string& key) {
  read_.insert(key);
  return table_ ? table_->get(key) : nullptr;
}

bool TableReader::has(const std::string& key) const {
  return table_ && table_->contains(key);
}

std::optional<double> TableReader::optional_number(const std::string& key, double lo, double hi,
                                                   const std::string& unit) {
  const toml::node* node = get(key);
  if (!node)
    return std::nullopt;
  const std::string in_unit = unit.empty() ? "" : " in " + unit;
  std::optional<double> v = node->value<double>();
  if (!node->is_number() || !v) {
    throw InputError(dotted(key),
                     fmt::format("must be a number{} (write e.g. {} = 1.0, units are part of the "
                                 "key name, not the value)",
                                 in_unit, key));
  }
  if (!std::isfinite(*v) || *v < lo || *v > hi)
    throw InputError(dotted(key),
                     fmt::format("must be in [{}, {}]{}, got {}", lo, hi, in_unit, *v));
  return v;
}

double TableReader::number(const std::string& key, double fallback, double lo, double hi,
                           const std::string& unit) {
  return optional_number(key, lo, hi, unit).value_or(fallback);
}

std::int64_t TableReader::integer(const std::string& key, std::int64_t fallback, std::int64_t lo,
                                  std::int64_t hi) {
  const toml::node* node = get(key);
  if (!node)
    return fallback;
  const auto v = node->value_exact<std::int64_t>();
  if (!v)
    throw InputError(dotted(key), "must be a whole number (no quotes, no decimal point)");
  if (*v < lo || *v > hi)
    throw InputError(dotted(key), fmt::format("must be in [{}, {}], got {}", lo, hi, *v));
  return *v;
}

std::string TableReader::choice(const std::string& key, const std::string& fallback,
                                const std::vector<std::string>& allowed) {
  const toml::node* node = get(key);
  if (!node)
    return fallback;
  const auto v = node->value_exact<std::string>();
  if (!v || std::find(allowed.begin(), allowed.end(), *v) == allowed.end())
    throw InputError(dotted(key),
                     fmt::format("must be one of \"{}\"", fmt::join(allowed, "\", \"")));
  return *v;
}

std::string TableReader::text(const std::string& key, const std::string& fallback) {
  const toml::node* node = get(key);
  if (!node)
    return fallback;
  const auto v = node->value_exact<std::string>();
  if (!v)
    throw InputError(dotted(key), "must be a string in quotes");
  return *v;
}

std::vector<std::string> TableReader::strings(const std::string& key,
                                              const std::vector<std::string>& fallback,
                                              const std::vector<std::string>& allowed) {
  const toml::node* node = get(key);
  if (!node)
    return fallback;
  const toml::array* arr = node->as_array();
  const std::string hint = fmt::format("must be a list of \"{}\"", fmt::join(allowed, "\", \""));
  if (!arr || arr->empty())
    throw InputError(dotted(key), hint);
  std::vector<std::string> out;
  for (const auto& x : *arr) {
    const auto v = x.value_exact<std::string>();
    if (!v || std::find(allowed.begin(), allowed.end(), *v) == allowed.end())
      throw InputError(dotted(key), hint);
    out.push_back(*v);
  }
  return out;
}

namespace {

// The values of a list key, each converted (and checked) by `take`; a single value is a list of
// one, an empty list is refused.
template <class T, class Take>
std::vector<T> list_values(const toml::node& node, const std::string& dotted_key, Take take) {
  std::vector<T> out;
  if (const toml::array* arr = node.as_array()) {
    for (const auto& x : *arr)
      out.push_back(take(x, out));
    if (out.empty())
      throw InputError(dotted_key, "must not be empty");
  } else {
    out.push_back(take(node, out));
  }
  return out;
}

} // namespace

std::vector<std::int64_t> TableReader::integers(const std::string& key,
                                                const std::vector<std::int64_t>& fallback,
                                                std::int64_t lo, std::int64_t hi) {
  const toml::node* node = get(key);
  if (!node)
    return fallback;
  return list_values<std::int64_t>(
      *node, dotted(key), [&](const toml::node& x, const std::vector<std::int64_t>& seen) {
        const auto v = x.value_exact<std::int64_t>();
        if (!v)
          throw InputError(dotted(key),
                           "must be a list of whole numbers (no quotes, no decimal point)");
        if (*v < lo || *v > hi)
          throw InputError(dotted(key),
                           fmt::format("values must be in [{}, {}], got {}", lo, hi, *v));
        if (std::find(seen.begin(), seen.end(), *v) != seen.end())
          throw InputError(dotted(key), fmt::format("lists {} twice", *v));
        return *v;
      });
}

std::vector<double> TableReader::numbers(const std::string& key,
                                         const std::vector<double>& fallback, double lo, double hi,
                                         const std::string& unit) {
  const toml::node* node = get(key);
  if (!node)
    return fallback;
  const std::string in_unit = unit.empty() ? "" : " in " + unit;
  return list_values<double>(
      *node, dotted(key), [&](const toml::node& x, const std::vector<double>&) {
        const auto v = x.value<double>();
        if (!x.is_number() || !v)
          throw InputError(dotted(key), "must be a list of numbers" + in_unit);
        if (!std::isfinite(*v) || *v < lo || *v > hi)
          throw InputError(dotted(key), fmt::format("values must be in [{}, {}]{}, got {}", lo, hi,
                                                    in_unit, *v));
        return *v;
      });
}

bool TableReader::flag(const std::string& key, bool fallback) {
  const toml::node* node = get(key);
  if (!node)
    return fallback;
  const auto v = node->value_exact<bool>();
  if (!v)
    throw InputError(dotted(key), "must be true or false");
  return *v;
}

std::vector<std::vector<double>> TableReader::rows(const std::string& key, std::size_t width) {
  const toml::node* node = get(key);
  std::vector<std::vector<double>> out;
  if (!node)
    return out;
  const auto fail = [&] {
    throw InputError(dotted(key), fmt::format("must be an array of [{}]-number arrays", width));
  };
  const toml::array* arr = node->as_array();
  if (!arr)
    fail();
  for (const auto& row : *arr) {
    const toml::array* r = row.as_array();
    if (!r || r->size() != width)
      fail();
    std::vector<double> values;
    for (const auto& x : *r) {
      const auto v = x.value<double>();
      if (!x.is_number() || !v)
        fail();
      values.push_back(*v);
    }
    out.push_back(std::move(values));
  }
  return out;
}

void TableReader::finish() const {
  if (!table_)
    return;
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (!read_.count(key))
      throw InputError(dotted(key), fmt::format("unknown key; the keys of [{}] are: {}", section_,
                                                fmt::join(read_, ", ")));
  }
}

toml::table parse_toml_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw InputError(path, fmt::format("TOML syntax error at line {}, column {}: {}", where.line,
                                       where.column, e.description()));
  }
}

void check_sections(const toml::table& root, const std::vector<std::string>& allowed,
                    const std::string& file) {
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      throw InputError(key, fmt::format("unknown section or key in {}; allowed: [{}]", file,
                                        fmt::join(allowed, "], [")));
    if (!v.is_table() && !v.is_array_of_tables())
      throw InputError(key, "must be a [section]");
  }
}

} // namespace g0lab::io
