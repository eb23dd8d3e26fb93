// What the benchmarks share: where the shared real meshes are, and running a piece of work or a
// program in a child process so that its wall time and peak RSS (wait4's ru_maxrss) are its own.
// Linux only (fork, posix_spawn, wait4).
//
// A note on peak RSS: Linux carries the parent's high-water mark into a child through fork and
// exec, so a parent that spawns programs to measure them must stay small itself; do the heavy work
// (reading meshes, measuring) in run_in_child.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

extern char** environ;

namespace ricci::bench {

// RICCI_SHARED_MESHES_DIR (from CMake), or $RICCI_SHARED_MESHES when set; empty when it is not a
// folder.
inline std::filesystem::path shared_meshes_dir() {
  std::filesystem::path dir = RICCI_SHARED_MESHES_DIR;
  if (const char* env = std::getenv("RICCI_SHARED_MESHES")) dir = env;
  return std::filesystem::is_directory(dir) ? dir : std::filesystem::path{};
}

struct ChildUsage {
  int status = 0;        // as from waitpid: WIFEXITED, WEXITSTATUS, WIFSIGNALED...
  double seconds = 0;    // wall time from the fork or spawn to the end of the wait
  double peak_mb = 0;    // ru_maxrss, in MiB
  bool spawned = false;  // false: fork or posix_spawn itself failed
  bool exited_ok() const { return spawned && WIFEXITED(status) && WEXITSTATUS(status) == 0; }
  // "exit 3", "signal 11", "not started"
  std::string describe() const {
    if (!spawned) return "not started";
    if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
    return "status " + std::to_string(status);
  }
};

inline ChildUsage wait_child(pid_t pid, std::chrono::steady_clock::time_point start) {
  ChildUsage u;
  u.spawned = true;
  rusage usage{};
  while (wait4(pid, &u.status, 0, &usage) < 0) {
    if (errno != EINTR) {
      u.spawned = false;
      return u;
    }
  }
  u.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  u.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  return u;
}

// Runs `work()` in a forked child and returns the trivially copyable value it returned, sent back
// through a pipe; nullopt when the child died before sending it (a crash, an uncaught exception).
template <class Work>
auto run_in_child(Work&& work, ChildUsage* usage = nullptr)
    -> std::optional<std::invoke_result_t<Work&>> {
  using Row = std::invoke_result_t<Work&>;
  static_assert(std::is_trivially_copyable_v<Row>, "the result crosses a pipe as bytes");
  int fd[2];
  if (pipe(fd) != 0) return std::nullopt;
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    close(fd[0]);
    const Row row = work();
    const bool sent = write(fd[1], &row, sizeof row) == static_cast<ssize_t>(sizeof row);
    _exit(sent ? 0 : 1);
  }
  close(fd[1]);
  Row row{};
  const bool got = read(fd[0], &row, sizeof row) == static_cast<ssize_t>(sizeof row);
  close(fd[0]);
  const ChildUsage u = wait_child(pid, start);
  if (usage) *usage = u;
  if (!got) return std::nullopt;
  return row;
}

// Runs the program argv[0] with arguments argv[1..], its stdout and stderr going to `log` (none
// when empty), and waits for it.
inline ChildUsage run_program(const std::vector<std::string>& argv,
                              const std::filesystem::path& log = {}) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return {};
  return wait_child(pid, start);
}

}  // namespace ricci::bench
