#include "g0lab/core/parallel.hpp"

#include <dlfcn.h>

namespace g0lab {

void set_blas_thread_count(int threads) {
  // Looked up at run time: the BLAS is whichever libblas.so.3 the system's alternatives select.
  using SetThreads = void (*)(int);
  if (auto set_blas = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    set_blas(threads);
}

} // namespace g0lab
