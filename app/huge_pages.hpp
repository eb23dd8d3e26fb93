// Transparent huge pages for the front ends' heaps.
//
// A large map allocates and first touches about 1 KB per face (the mesh, the flow's states, the
// Cholesky factor, the output); on a virtual machine each 4 KB page fault is expensive. glibc
// (>= 2.35) can advise the kernel to back malloc's heap and its mmap'd chunks with 2 MB pages
// (tunable glibc.malloc.hugetlb=1: madvise(MADV_HUGEPAGE)), but reads its tunables only at
// start-up. So a front end that finds the kernel in THP "madvise" mode and the tunable unset sets
// it and re-executes itself, once. Measured on a 1M-face disk map (`ricci map`, 2-core VM):
// 12.4 s -> 9.5 s whole process, peak memory unchanged (bench_flow prints the current figures).
//
//
// The same re-execution fixes malloc's mmap threshold at 4 MB (glibc.malloc.mmap_threshold;
// glibc otherwise raises it up to 32 MB as large blocks are freed, and the heaps of the worker
// threads then keep tens of MB that were freed but stay resident). Measured on the 1M-face disk:
// peak RSS 711-761 MB (it varies with which thread freed what) -> 694-697 MB, and on a 1.69M-face
// sphere 1316 -> 1247-1258 MB, time unchanged within the noise; 1 MB saves 10 MB more but costs
// a second, as blocks returned to the kernel are faulted in again.
//
// It also keeps the top of the heap up to 256 MB (glibc.malloc.trim_threshold; with the mmap
// threshold fixed, glibc's dynamic thresholds are off and the trim threshold would stay at its
// default 128 KB, giving back memory that the next step faults in again):
// 8 alternating runs each, median whole process, camelhead 0.255 -> 0.24 s, face 0.215 -> 0.185 s;
// 1M-face disk and 1.69M-face sphere the same within the noise, peak RSS within 0.5%. The large
// factorizations, where a flow peaks, trim the heap themselves (SparseCholesky).
//
// For a front end that runs its BLAS on one thread (app/blas_threads.hpp), the re-execution also
// sets OPENBLAS_NUM_THREADS=1, unless the user chose a count: OpenBLAS then starts no worker
// thread at all. Set at run time instead, the count comes after OpenBLAS's start-up, whose
// worker spins on sched_yield for about 2^28 cycles beside the map's own threads. Whole process,
// 10 runs each, alternating with the binary before: face 0.199 -> 0.169 s; with the variable set
// by hand, 3 x 10 runs: face 0.218 -> 0.196 s, camelhead 0.274 -> 0.248 s. Where nothing else
// calls for the re-execution, it happens for this alone.
//
// The tunables are skipped when the kernel's mode is "always" (nothing to gain) or "never", when
// GLIBC_TUNABLES already names the tunable, and after the one re-execution; the BLAS count when
// the user chose one. The whole re-execution is skipped when RICCI_NO_HUGE_PAGES is set (set it
// when debugging under gdb; the BLAS count is then set at run time), in sanitizer builds, under
// valgrind and when the program was started through the dynamic loader. If
// exec fails the process simply goes on as it is. Library users (the Python module) can set
// GLIBC_TUNABLES=glibc.malloc.hugetlb=1 themselves.
#pragma once

#include <sys/auxv.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "blas_threads.hpp"

namespace ricci::app {

// GLIBC_TUNABLES for the re-execution: `old` (the current value, "" if unset) with the three
// tunables above added, each unless `old` sets it already.
inline std::string huge_page_tunables(const std::string& old) {
  std::string ours = "glibc.malloc.hugetlb=1";
  if (old.find("glibc.malloc.mmap_threshold") == std::string::npos)
    ours += ":glibc.malloc.mmap_threshold=4194304";
  if (old.find("glibc.malloc.trim_threshold") == std::string::npos)
    ours += ":glibc.malloc.trim_threshold=268435456";
  return old.empty() ? ours : old + ":" + ours;
}

// What the re-execution adds: the tunables (THP in "madvise" mode, GLIBC_TUNABLES not naming
// glibc.malloc.hugetlb, not re-executed for them yet) and one BLAS thread (wanted by the front
// end, no count chosen by the user). Neither: no re-execution.
struct ReexecPlan {
  bool tunables = false;
  bool one_blas_thread = false;
};
inline ReexecPlan reexec_plan(const std::string& thp_mode, const std::string& tunables,
                              bool already_set, bool blas_chosen, bool want_one_blas_thread) {
  ReexecPlan p;
  p.tunables = !already_set && thp_mode.find("[madvise]") != std::string::npos &&
               tunables.find("glibc.malloc.hugetlb") == std::string::npos;
  p.one_blas_thread = want_one_blas_thread && !blas_chosen;
  return p;
}

// `one_blas_thread`: the front end runs its BLAS on one thread (see above).
inline void reexec_with_huge_pages(char** argv, bool one_blas_thread = false) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return;  // the sanitizers bring their own allocator: the tunable would do nothing
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
  return;
#endif
#endif
  if (std::getenv("RICCI_NO_HUGE_PAGES")) return;
  // Under valgrind (whose preload shows in LD_PRELOAD) the re-executed process would run outside
  // the tool; started through the dynamic loader (ld.so ricci ...), /proc/self/exe is the loader.
  if (const char* preload = std::getenv("LD_PRELOAD");
      preload && std::string(preload).find("valgrind") != std::string::npos)
    return;
  if (::getauxval(AT_BASE) == 0) return;  // no interpreter: static, or run as the loader itself
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  const std::string old = tunables ? tunables : "";
  std::string mode;
  {
    std::ifstream mode_file("/sys/kernel/mm/transparent_hugepage/enabled");  // closed before exec
    std::getline(mode_file, mode);
  }
  const ReexecPlan plan = reexec_plan(mode, old, std::getenv("RICCI_HUGE_PAGES_SET") != nullptr,
                                      blas_count_chosen(), one_blas_thread);
  if (!plan.tunables && !plan.one_blas_thread) return;
  auto undo = [&] {
    if (plan.tunables) {
      if (tunables)
        ::setenv("GLIBC_TUNABLES", old.c_str(), 1);
      else
        ::unsetenv("GLIBC_TUNABLES");
      ::unsetenv("RICCI_HUGE_PAGES_SET");
    }
    if (plan.one_blas_thread) ::unsetenv("OPENBLAS_NUM_THREADS");
  };
  if (plan.tunables && (::setenv("RICCI_HUGE_PAGES_SET", "1", 1) != 0 ||
                        ::setenv("GLIBC_TUNABLES", huge_page_tunables(old).c_str(), 1) != 0)) {
    undo();
    return;
  }
  if (plan.one_blas_thread && ::setenv("OPENBLAS_NUM_THREADS", "1", 1) != 0) {
    undo();
    return;
  }
  ::execv("/proc/self/exe", argv);
  undo();  // exec failed: carry on unchanged
}

}  // namespace ricci::app
