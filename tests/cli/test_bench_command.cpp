// `g0lab bench`: one JSON line per timed thread count, naming the CPU and the vector
// instructions of the build, since the ratio against the peer code depends on both.
#include "../support/command_line.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>
#include <string>
#include <vector>

namespace g0lab::test {
namespace {

TEST(BenchCommand, PrintsOneJsonLinePerThreadCountWithTheMachine) {
  // No settle (any energy passes): the timing of a fresh pour is enough to check the lines.
  const Outcome o = run_g0lab("bench pour-spheres --settle-steps 1 --settle-energy 1e9 "
                              "--timed-steps 20 --timed-threads 1,2");
  ASSERT_EQ(o.code, 0) << o.output;
  std::vector<nlohmann::json> lines;
  std::istringstream in(o.output);
  for (std::string line; std::getline(in, line);)
    lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 2u) << o.output;
  for (int k = 0; k < 2; ++k) {
    const auto& j = lines[k];
    EXPECT_EQ(j.at("code"), "g0lab");
    EXPECT_EQ(j.at("case"), "pour-spheres");
    EXPECT_EQ(j.at("threads"), k + 1);
    EXPECT_EQ(j.at("spheres"), 4000); // shared/bench: 4000 spheres
    EXPECT_EQ(j.at("steps"), 20);
    EXPECT_GT(j.at("steps_per_s").get<double>(), 0.0);
    // A fresh pour at rest in the air: listed neighbours, hardly any of them touching yet.
    EXPECT_GE(j.at("neighbours_per_sphere").get<double>(),
              j.at("contacts_per_sphere").get<double>());
    EXPECT_GE(j.at("wall_contacts").get<double>(), 0.0);
    EXPECT_FALSE(j.at("cpu").get<std::string>().empty());
    const std::string simd = j.at("simd");
    EXPECT_TRUE(simd == "avx512" || simd == "avx2" || simd == "avx" || simd == "sse2 or none")
        << simd;
  }
}

} // namespace
} // namespace g0lab::test
