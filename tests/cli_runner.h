// Runs the project's executables from tests, as a user would: exit status and combined output.
#pragma once
#include <string>
#include <sys/types.h>

namespace dcuprl::testing {

struct CommandResult {
  int exit_code = -1;  // 128 + signal when killed
  std::string output;  // stdout and stderr
};

// `args` is a shell-quoted argument string appended to bin/<program>.
CommandResult run_tool(const std::string& program, const std::string& args);
CommandResult run_command(const std::string& command);  // a shell command line
// run_tool with DCUPRL_KILL_AT=<point>:<n>: the tool kills itself at its n-th pass of `point`
// (core/fault_injection.h); exit code 137 when it did.
CommandResult run_tool_killed_at(const std::string& program, const std::string& args, const std::string& point, int n);
// Starts bin/<program> in the background (output to log_path); returns its pid.
pid_t start_tool(const std::string& program, const std::string& args, const std::string& log_path);
int wait_tool(pid_t pid);  // exit code, or 128 + signal
std::string fresh_dir(const std::string& name);
std::string read_text(const std::string& path);  // a whole file, "" when missing  // empty folder under the build's test_tmp

}  // namespace dcuprl::testing
