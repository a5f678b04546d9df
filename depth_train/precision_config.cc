// The precision keys of a configuration (precision.h); apart from precision.cc so that the networks build
// without the configuration's YAML library (tools/gpu builds them against a bare LibTorch).
#include "core/config.h"
#include "depth_train/precision.h"

namespace dcuprl {

Precision read_precision(const Config& config, const std::string& key) {
  return parse_precision(config.get<std::string>(key, "fp32"), config.origin_of(key) + ": " + key);
}

Precision configured_precision(Config& config, const std::string& key, const std::string& flag, const std::string& device) {
  if (!flag.empty()) config.set_override(key + "=" + flag);
  const Precision requested = read_precision(config, key);
  const Precision resolved = resolve_precision(requested, device);
  if (resolved != requested) config.set_override(key + "=" + precision_name(resolved));
  return resolved;
}

}  // namespace dcuprl
