// Tensors by name in the file format Python's torch.load reads: a pickle in a zip archive, as torch.save
// writes it (LibTorch's pickle_save). Read: a plain dict of tensors, or a dict that holds one under
// "state_dict" (SC-SfMLearner's checkpoints). A state_dict saved as it is from Python (an OrderedDict
// with its metadata) or in the pre-1.6 format is beyond LibTorch's unpickler: tools/torch_weights.py
// (Debian's python3-torch) rewrites such a file as a plain dict, and the error says so.
#pragma once
#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

namespace dcuprl {

using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

// In the file's order; names lose a leading "module." (a DataParallel model's state_dict).
NamedTensors read_state_dict(const std::string& path);

// {"state_dict": tensors, <string entries>...}, written to `path.partial` and renamed.
void write_state_dict(const std::string& path, const NamedTensors& tensors,
                      const std::vector<std::pair<std::string, std::string>>& string_entries = {});

}  // namespace dcuprl
