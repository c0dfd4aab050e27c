// OpenMP helpers. Floating-point sums go through per-thread partials added in thread order,
// so a run with the same seed and thread count is bit-for-bit reproducible (an OpenMP
// `reduction(+)` combines partials in an unspecified order).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace g0lab {

inline int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// OpenMP threads of the calling thread (of the parallel regions it starts).
inline void set_openmp_thread_count(int threads) {
#ifdef _OPENMP
  omp_set_num_threads(threads);
#else
  (void)threads;
#endif
}

// Threads of the BLAS under CHOLMOD and UMFPACK when it is OpenBLAS (a process-wide setting):
// idle OpenBLAS threads spin, and beside busy OpenMP threads or other study workers a 300-clump
// solve took 43 s with them instead of 11 s.
void set_blas_thread_count(int threads);

// Both, for a process that runs one job (the command line).
inline void set_thread_count(int threads) {
  set_openmp_thread_count(threads);
  set_blas_thread_count(threads);
}

// Threads of the enclosing parallel region (1 outside one).
inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

// While alive, parallel regions that the calling thread starts run on that thread alone (the
// setting belongs to the calling thread's data environment, so other threads are untouched).
class SerialOpenMP {
public:
#ifdef _OPENMP
  SerialOpenMP() : levels_(omp_get_max_active_levels()) {
    omp_set_max_active_levels(0);
  }
  ~SerialOpenMP() {
    omp_set_max_active_levels(levels_);
  }
#endif
  SerialOpenMP(const SerialOpenMP&) = delete;
  SerialOpenMP& operator=(const SerialOpenMP&) = delete;

private:
#ifdef _OPENMP
  int levels_;
#endif
};

inline int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

// Sets flush-to-zero and denormals-are-zero on every OpenMP thread. Damped velocities of resting
// clumps decay geometrically into the subnormal range, where x86 arithmetic is ~100x slower;
// values below 1e-308 carry no physics.
inline void enable_flush_to_zero() {
#if defined(__SSE__)
#pragma omp parallel
  _mm_setcsr(_mm_getcsr() | 0x8040);
#endif
}

// Seconds on a monotonic clock, for timing work (not results).
inline double wall_clock_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Contiguous shares of the items [0, n) for the threads of a team: thread t takes
// [bounds[t], bounds[t+1]). Passes over the same items in a step take the same shares, so that
// an item's data stays in one core's cache (between the two cores of these machines a line
// moved at a cost that made a pass with other shares slower on two threads than on one).
struct TeamShares {
  std::vector<int> bounds; // team size + 1 entries; any other size: equal shares
  // The calling thread's share, inside a parallel region (all of [0, n) outside one).
  std::pair<int, int> mine(int n) const {
    const int t = thread_id(), team = team_size();
    if (static_cast<int>(bounds.size()) == team + 1)
      return {bounds[t], bounds[t + 1]};
    return {static_cast<int>(static_cast<std::int64_t>(n) * t / team),
            static_cast<int>(static_cast<std::int64_t>(n) * (t + 1) / team)};
  }
};

// Sums of the N components of term(i) (a std::array<double, N>) for i in [0, n), the same bits
// on any thread count: fixed blocks of items, each summed in order, the blocks added in order.
template <std::size_t N, class Term> std::array<double, N> blocked_sums(int n, Term&& term) {
  constexpr int block = 512;
  const int blocks = (n + block - 1) / block;
  std::vector<std::array<double, N>> partial(blocks);
#pragma omp parallel for schedule(static)
  for (int b = 0; b < blocks; ++b) {
    std::array<double, N> s{};
    for (int i = b * block; i < std::min(n, (b + 1) * block); ++i) {
      const std::array<double, N> t = term(i);
      for (std::size_t k = 0; k < N; ++k)
        s[k] += t[k];
    }
    partial[b] = s;
  }
  std::array<double, N> total{};
  for (const auto& p : partial)
    for (std::size_t k = 0; k < N; ++k)
      total[k] += p[k];
  return total;
}

// Sum of term(i) for i in [0, n), reproducible for a given thread count.
template <class Term> double ordered_sum(int n, Term&& term) {
  std::vector<double> partial(thread_count(), 0.0);
#pragma omp parallel
  {
    double s = 0.0;
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i)
      s += term(i);
    partial[thread_id()] = s;
  }
  double total = 0.0;
  for (double p : partial)
    total += p;
  return total;
}

} // namespace g0lab
