// The microstructure of a prepared specimen, as analysis.json records it (io/measurement_files).
// Assembled by `analyse` (study/measure_jobs).
#pragma once

#include "g0lab/analysis/microstructure.hpp"

#include <cstddef>

namespace g0lab {

struct AnalysisReport {
  Microstructure prepared; // the specimen as prepared
  std::size_t clumps = 0, subspheres = 0;
};

} // namespace g0lab
