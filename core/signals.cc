#include "core/signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <string>

#include "core/error.h"

namespace dcuprl {
namespace {

std::atomic<int> g_stop_signals{0};

extern "C" void on_stop_signal(int) {
  if (g_stop_signals.fetch_add(1) >= 1) _exit(130);
  const char msg[] = "\nstop requested: finishing the current unit of work (signal again to abort)\n";
  ssize_t ignored = ::write(2, msg, sizeof(msg) - 1);
  (void)ignored;
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool stop_requested() { return g_stop_signals.load() > 0; }

void request_stop() { g_stop_signals.fetch_add(1); }

void throw_if_stop_requested(const char* where) {
  if (stop_requested()) throw Interrupted(std::string("interrupted during ") + where + "; rerun with --resume");
}

}  // namespace dcuprl
