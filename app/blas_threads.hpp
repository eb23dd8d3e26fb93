// One BLAS thread for the front ends, unless the user chose a count.
//
// CHOLMOD's supernodal factorization calls the BLAS on dense blocks the size of a separator. On
// a surface mesh these are small (a few hundred to a few thousand columns), and OpenBLAS's
// threads gain little there: after each call its idle workers spin on sched_yield for about
// 2^28 cycles (OPENBLAS_THREAD_TIMEOUT) before they sleep, taking a core from the TBB threads
// that assemble the Hessian and evaluate the line search. Measured on a 1M-face disk map (`ricci
// map`, 2-core VM, alternating runs): 6.5-9.1 s whole process with OpenBLAS's default of one
// thread per core, 6.4-8.9 s with one thread (the same within this VM's noise), with 1.4-2.0 s
// of system time instead of 2.9-4.6; `ricci batch --jobs 2` over six shared meshes: 10.4-11.6 s
// -> 8.9-9.8 s. bench_flow times its floor both ways and keeps the faster.
//
// The count is set through OpenBLAS's own entry point, looked up at run time, so that another
// BLAS (the reference one, BLIS, MKL) is left as it is. Skipped when OPENBLAS_NUM_THREADS,
// GOTO_NUM_THREADS or OMP_NUM_THREADS is set: the user's choice stands. With an OpenMP build of
// OpenBLAS (Debian's default is the pthreads one) the count is per calling thread, so that
// `ricci batch` workers would run on OpenBLAS's default: slower, never wrong.
#pragma once

#include <dlfcn.h>

#include <cstdlib>
#include <initializer_list>

namespace ricci::app {

// OpenBLAS's thread count for the calls that follow; false (nothing changed) under another BLAS.
inline bool set_blas_threads(int n) {
  using SetThreads = void (*)(int);
  void* f = ::dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
  if (!f) return false;
  reinterpret_cast<SetThreads>(f)(n);
  return true;
}

// OpenBLAS's thread count now, or 0 under another BLAS.
inline int blas_threads() {
  using GetThreads = int (*)();
  void* f = ::dlsym(RTLD_DEFAULT, "openblas_get_num_threads");
  return f ? reinterpret_cast<GetThreads>(f)() : 0;
}

// Whether the user chose a BLAS thread count (OPENBLAS_NUM_THREADS, GOTO_NUM_THREADS or
// OMP_NUM_THREADS set): then it stands.
inline bool blas_count_chosen() {
  for (const char* name : {"OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS"})
    if (std::getenv(name)) return true;
  return false;
}

// One thread unless the user set a count; returns whether the count was changed.
// (The front ends' re-execution sets OPENBLAS_NUM_THREADS=1 before OpenBLAS starts, which saves
// its start-up thread: app/huge_pages.hpp. This is for where it did not happen.)
inline bool single_threaded_blas() {
  return !blas_count_chosen() && set_blas_threads(1);
}

}  // namespace ricci::app
