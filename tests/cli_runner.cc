#include "cli_runner.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace dcuprl::testing {

namespace {
int decode_status(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}
}  // namespace

CommandResult run_tool(const std::string& program, const std::string& args) {
  return run_command(std::string(DCUPRL_BIN_DIR) + "/" + program + " " + args);
}

CommandResult run_tool_killed_at(const std::string& program, const std::string& args, const std::string& point, int n) {
  return run_command("DCUPRL_KILL_AT=" + point + ":" + std::to_string(n) + " " + std::string(DCUPRL_BIN_DIR) + "/" +
                     program + " " + args);
}

CommandResult run_command(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) result.output.append(buf.data(), n);
  result.exit_code = decode_status(::pclose(pipe));
  return result;
}

pid_t start_tool(const std::string& program, const std::string& args, const std::string& log_path) {
  const std::string cmd = "exec " + std::string(DCUPRL_BIN_DIR) + "/" + program + " " + args + " >" + log_path + " 2>&1";
  pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int wait_tool(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return decode_status(status);
}

std::string fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(DCUPRL_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace dcuprl::testing
