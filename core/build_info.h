// Facts about this build that outputs record: the git revision and the host.
#pragma once
#include <string>

namespace dcuprl {

std::string git_revision();
std::string host_name();
std::string utc_timestamp();  // ISO 8601, seconds
// The assets folder: $DCUPRL_ASSETS_DIR, else the source tree's assets/ (fixed at build time).
std::string assets_dir();

}  // namespace dcuprl
