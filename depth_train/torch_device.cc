#include "depth_train/torch_device.h"

#include "core/error.h"

namespace dcuprl {

torch::Device torch_device(const std::string& name) {
  if (name == "cuda" || (name == "auto" && torch::cuda::is_available())) {
    if (!torch::cuda::is_available()) throw InputError("--device cuda: this LibTorch has no CUDA device");
    return torch::Device(torch::kCUDA);
  }
  if (name != "cpu" && name != "auto") throw InputError("--device " + name + ": expected cpu, cuda or auto");
  return torch::Device(torch::kCPU);
}

}  // namespace dcuprl
