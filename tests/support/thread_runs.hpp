// The force kernel on one state run on several thread counts and splits of the rows, for the
// tests that hold it to the same bits on each.
#pragma once

#include "g0lab/contact/contact_forces.hpp"
#include "g0lab/core/parallel.hpp"

#include <vector>

namespace g0lab::test {

struct ThreadRun {
  int threads;
  std::vector<double> busy; // a measured imbalance to split by, or none
};

struct ThreadRunResult {
  Specimen specimen;
  NeighborList list;
  std::vector<ForceStats> stats; // per evaluation
};

// `evaluations` force evaluations (the shear history builds up) of a copy of `s` per run, with
// a fresh list of skin 1e-4 m and step 1e-7 s, at steps 1, 2, ... of which only the second
// measures (a periodic cell's other steps sum its normal stresses alone); the thread count is
// restored afterwards.
inline std::vector<ThreadRunResult>
forces_on_threads(const Specimen& s, const std::vector<ThreadRun>& runs, int evaluations = 3) {
  const int threads_before = thread_count();
  std::vector<ThreadRunResult> results;
  for (const ThreadRun& r : runs) {
    set_openmp_thread_count(r.threads);
    ThreadRunResult result{s, NeighborList(1e-4), {}};
    result.list.build(result.specimen);
    if (!r.busy.empty())
      result.list.rebalance(r.busy);
    ContactForces forces;
    for (int k = 0; k < evaluations; ++k) {
      result.specimen.step = k + 1;
      result.stats.push_back(forces.compute(result.specimen, result.list, 1e-7, k == 1));
    }
    results.push_back(std::move(result));
  }
  set_openmp_thread_count(threads_before);
  return results;
}

} // namespace g0lab::test
