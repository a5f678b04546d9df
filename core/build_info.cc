#include "core/build_info.h"

#include <unistd.h>

#include <cstdlib>
#include <ctime>

#include "dcuprl_git_rev.h"

namespace dcuprl {

std::string git_revision() { return DCUPRL_GIT_REV; }

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

std::string utc_timestamp() {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string assets_dir() {
  if (const char* env = std::getenv("DCUPRL_ASSETS_DIR"); env && *env) return env;
  return DCUPRL_SOURCE_ASSETS_DIR;
}

}  // namespace dcuprl
