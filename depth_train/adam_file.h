// Adam's state saved by parameter position, so that the same state gives the same bytes in every process.
// LibTorch's own optimizer archive keys each parameter's state by its tensor's memory address
// (`state_["0x557c..."]`), so two identical runs wrote optimizer files whose bytes differ, and the
// registry's artifact hashes with them. Files of that older kind still load.
#pragma once
#include <string>
#include <vector>

namespace at {
class Tensor;
}
namespace torch {
namespace optim {
class Adam;
}
}  // namespace torch
namespace c10 {
struct Device;
}

namespace dcuprl {

void save_adam(const torch::optim::Adam& adam, const std::string& path);
// InputError naming the file when its groups or shapes do not match the optimizer's.
void load_adam(torch::optim::Adam& adam, const std::string& path, const c10::Device& device);
// Forgets these parameters' moments and step count: their next step is Adam's first (the rate times the
// gradient's sign), as in a fresh optimizer, while the other parameters keep theirs.
void clear_adam_state(torch::optim::Adam& adam, const std::vector<at::Tensor>& params);

}  // namespace dcuprl
