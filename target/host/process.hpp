#pragma once
// Child processes of the WCET driver (host side): commands run to the end
// with their output captured, and a background co-runner stopped by its
// own process-group id.
#include <sys/types.h>
#include <string>
#include <vector>

namespace jezero::wcet {

struct CommandResult {
  int exit_status = -1;  // -1: did not start or was killed by a signal
  std::string output;    // stdout and stderr, interleaved
};
// Runs argv[0] (searched in PATH) with argv, waits, returns the status and output.
CommandResult run_command(const std::vector<std::string>& argv);
// The same, throwing std::runtime_error with the output when the status is not 0.
std::string run_checked(const std::vector<std::string>& argv, const std::string& what);
std::string join_command(const std::vector<std::string>& argv);
bool on_path(const std::string& program);

// A co-runner (stress-ng) in its own process group, stopped (SIGTERM to
// that group, then waited for) when this object goes.
class CoRunner {
 public:
  explicit CoRunner(const std::vector<std::string>& argv);
  ~CoRunner();
  CoRunner(const CoRunner&) = delete;
  CoRunner& operator=(const CoRunner&) = delete;
  const std::string& command() const { return command_; }

 private:
  pid_t pid_ = -1;
  std::string command_;
};

}  // namespace jezero::wcet
