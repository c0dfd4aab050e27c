// The findings of the reference DEM study (DESIGN.md section 1), each checked against a study's
// own data: the measure that decides it, its value with an uncertainty, and a verdict. The rules
// are in docs/studies.md ("Claims"); no rule is tuned to a result.
//
// Uncertainties are standard errors: of a mean over seeds, of a fitted parameter, or of a
// combination of independent means. An estimate x with standard error s decides a bound b when
// its interval x +- 2s lies wholly on one side of b; when it straddles b, or s cannot be estimated
// (one realization), the verdict is "inconclusive".
#pragma once

#include "g0lab/study/summary.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace g0lab::study {

enum class Verdict { supported, contradicted, inconclusive };

std::string verdict_name(Verdict v);

struct Estimate {
  double value = 0, se = 0; // se NaN: unknown
};

// The interval rules above: the claim "value > bound", "value < bound", "lo <= value <= hi".
Verdict exceeds(Estimate e, double bound);
Verdict falls_below(Estimate e, double bound);
Verdict lies_within(Estimate e, double lo, double hi);
// Contradicted when any part is, supported when every part is, else inconclusive.
Verdict all_of(const std::vector<Verdict>& parts);

struct Claim {
  std::string id;        // "1" .. "7b"
  std::string statement; // the reference study's finding
  std::string measure;   // what decides it
  std::string value;     // the measure's value from this study, with its uncertainty
  Verdict verdict = Verdict::inconclusive;
  std::string reason;     // the rule as applied, or what is missing
  nlohmann::json numbers; // the values behind the verdict
};

// Claims from the result rows (results.json "rows") and their summary over seeds. The rows of
// the primary measurement decide (the probe when there is one).
std::vector<Claim> check_claims(const std::vector<io::ResultRow>& rows,
                                const std::vector<Condition>& conditions);

nlohmann::json claims_json(const std::vector<Claim>& claims);

} // namespace g0lab::study
