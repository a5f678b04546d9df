// libFuzzer target: a world file and a profile from arbitrary text (issue 12). The bytes are parsed as a
// config (YAML), then read as a world file (every section, every range check) and as a profile's task
// (rl.reward). Bad text must end in a dcuprl::Error naming the file and the key; anything else (a crash,
// yaml-cpp's own exceptions, a sanitizer report) is a bug.
#include <cstdint>
#include <string>

#include "collect/world_spec.h"
#include "core/config.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const dcuprl::Config config = dcuprl::Config::from_text(text, "fuzz/world.yaml");
    try {
      dcuprl::parse_world_spec(config, "/nonexistent-fuzz-world");
    } catch (const dcuprl::Error&) {
    }
    dcuprl::profile_reward_edit(config);
  } catch (const dcuprl::Error&) {
    // a named error: what bad text must give
  }
  return 0;
}
