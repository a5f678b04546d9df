// SIGINT/SIGTERM set a flag that long loops poll at safe points (between blocks, steps, iterations), so a
// run stops with its files consistent, is marked interrupted, and exits 130. A second signal exits at once.
#pragma once

namespace dcuprl {

void install_stop_handlers();
bool stop_requested();
void request_stop();  // for tests and for internal aborts
void throw_if_stop_requested(const char* where);  // throws Interrupted

}  // namespace dcuprl
