#include "depth_train/weight_transfer.h"

#include <functional>
#include <map>
#include <sstream>

#include "core/error.h"

namespace dcuprl {
namespace {

using NameMap = std::function<std::string(const std::string& ours)>;

std::string shape_text(const torch::Tensor& t) {
  std::ostringstream s;
  s << t.sizes();
  return s.str();
}

std::string disp_name(const std::string& ours) {
  const std::string decoder = "decoder.";
  if (ours.rfind(decoder, 0) != 0) return ours;
  const size_t dot = ours.find('.', decoder.size());
  const int index = std::stoi(ours.substr(decoder.size(), dot - decoder.size()));
  const std::string rest = ours.substr(dot + 1);  // conv.weight
  return "decoder.decoder." + std::to_string(index) + (index < 10 ? ".conv." : ".") + rest;
}

std::string pose_name(const std::string& ours) {
  const std::string decoder = "decoder.";
  return ours.rfind(decoder, 0) == 0 ? "decoder.net." + ours.substr(decoder.size()) : ours;
}

NamedTensors tensors_of(torch::nn::Module& module, const NameMap& theirs) {
  NamedTensors out;
  for (const auto& p : module.named_parameters()) out.emplace_back(theirs(p.key()), p.value());
  for (const auto& b : module.named_buffers()) out.emplace_back(theirs(b.key()), b.value());
  return out;
}

// Sets every parameter and buffer of `module` from the file's tensor of the mapped name; `adapt` may
// reshape a tensor on its way in (PoseNet's conv1).
WeightTransfer load_by_name(const std::string& path, torch::nn::Module& module, const NameMap& theirs,
                            const std::function<torch::Tensor(const std::string&, torch::Tensor)>& adapt = {}) {
  std::map<std::string, torch::Tensor> file;
  for (auto& [name, tensor] : read_state_dict(path)) file[name] = tensor;
  WeightTransfer transfer;
  std::map<std::string, bool> used;
  torch::NoGradGuard no_grad;
  for (const auto& [name, target] : tensors_of(module, theirs)) {
    const auto found = file.find(name);
    if (found == file.end()) throw InputError(path + ": no tensor '" + name + "', which this network needs");
    torch::Tensor source = adapt ? adapt(name, found->second) : found->second;
    if (source.sizes() != target.sizes()) {
      throw InputError(path + ": tensor '" + name + "' has shape " + shape_text(found->second) + ", this network's is " +
                       shape_text(target) + " (another architecture? depth.layers)");
    }
    target.copy_(source.to(target.dtype()));
    used[name] = true;
    ++transfer.loaded;
  }
  for (const auto& [name, tensor] : file) {
    if (!used.count(name)) transfer.unused.push_back(name);
  }
  return transfer;
}

}  // namespace

WeightTransfer load_torchvision_encoder(const std::string& path, ResNetEncoder& encoder, int input_images) {
  return load_by_name(path, *encoder, [](const std::string& ours) { return ours; },
                      [input_images](const std::string& name, torch::Tensor t) {
                        if (name != "conv1.weight" || input_images == 1 || t.dim() != 4) return t;
                        return torch::cat(std::vector<torch::Tensor>(static_cast<size_t>(input_images), t), 1) /
                               static_cast<double>(input_images);
                      });
}

WeightTransfer load_scsfm_disp(const std::string& path, DispResNet& disp) { return load_by_name(path, *disp, disp_name); }
WeightTransfer load_scsfm_pose(const std::string& path, PoseResNet& pose) { return load_by_name(path, *pose, pose_name); }

NamedTensors scsfm_disp_tensors(DispResNet& disp) { return tensors_of(*disp, disp_name); }
NamedTensors scsfm_pose_tensors(PoseResNet& pose) { return tensors_of(*pose, pose_name); }

}  // namespace dcuprl
