// LibTorch objects (modules, optimizers, tensors, archives) saved to a file that appears only when
// complete. torch::save to a path ends the process in std::terminate when the disk fills (its stream
// writer's destructor throws); serialised into memory and written with checked writes, a full disk is a
// RunError naming the file, and nothing half-written is left under the final name. Not fsynced, as
// torch::save did not: these files go into checkpoint folders committed as a set.
#pragma once
#include <sstream>
#include <string>

#include <torch/serialize.h>

#include "core/atomic_file.h"

namespace dcuprl {

template <typename Value>
void save_torch_file(const Value& value, const std::string& path) {
  std::ostringstream bytes;
  torch::save(value, bytes);
  write_file_atomically(path, bytes.str(), false);
}

inline void save_torch_archive(torch::serialize::OutputArchive& archive, const std::string& path) {
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_file_atomically(path, bytes.str(), false);
}

}  // namespace dcuprl
