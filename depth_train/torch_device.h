// The LibTorch device a --device option names: cpu, cuda, or auto (cuda where this LibTorch has it).
#pragma once
#include <torch/torch.h>

#include <string>

namespace dcuprl {

torch::Device torch_device(const std::string& name);  // InputError for another name or a missing CUDA device

}  // namespace dcuprl
