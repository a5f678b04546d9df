#include "core/fault_injection.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace dcuprl {

namespace {

struct KillSpec {
  std::string point;  // empty: the hook is off
  long count = 0;
};

KillSpec read_kill_spec() {
  KillSpec spec;
  const char* value = std::getenv("DCUPRL_KILL_AT");
  if (!value || !*value) return spec;
  const char* colon = std::strrchr(value, ':');
  char* end = nullptr;
  const long n = colon ? std::strtol(colon + 1, &end, 10) : 0;
  if (!colon || colon == value || n < 1 || *end != '\0') {
    std::fprintf(stderr, "DCUPRL_KILL_AT=%s: expected <point>:<n> with n >= 1\n", value);
    std::_Exit(2);
  }
  spec.point.assign(value, colon);
  spec.count = n;
  return spec;
}

}  // namespace

void kill_point(const char* point) {
  static const KillSpec spec = read_kill_spec();
  if (spec.point.empty() || spec.point != point) return;
  static std::atomic<long> passes{0};
  if (++passes == spec.count) {
    std::fprintf(stderr, "DCUPRL_KILL_AT: killed at %s %ld\n", point, spec.count);
    std::fflush(stderr);
    ::kill(::getpid(), SIGKILL);
  }
}

}  // namespace dcuprl
