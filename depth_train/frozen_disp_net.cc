#include "depth_train/frozen_disp_net.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace dcuprl {
namespace {

namespace nn = torch::nn;

// The TorchScript text of DispResNet's eval-mode forward, one statement per operation, each weight an
// attribute of the module named by its state_dict path with '.' -> '_'.
class ForwardSource {
 public:
  explicit ForwardSource(torch::jit::Module& target) : target_(target) {}

  std::string conv(nn::Module& parent, const std::string& path, const std::string& in) {
    auto& c = *parent.named_children()[leaf(path)]->as<nn::Conv2d>();
    const auto stride = *c.options.stride();
    const auto pad = c10::get<torch::ExpandingArray<2>>(c.options.padding());
    const std::string bias = c.options.bias() ? attribute(path + ".bias", c.bias) : "None";
    return let("torch.conv2d(" + in + ", " + attribute(path + ".weight", c.weight) + ", " + bias + ", [" +
               std::to_string(stride[0]) + ", " + std::to_string(stride[1]) + "], [" + std::to_string((*pad)[0]) +
               ", " + std::to_string((*pad)[1]) + "])");
  }

  std::string batch_norm(nn::Module& parent, const std::string& path, const std::string& in) {
    auto& b = *parent.named_children()[leaf(path)]->as<nn::BatchNorm2d>();
    std::ostringstream eps;
    eps.precision(17);
    eps << b.options.eps();
    return let("torch.batch_norm(" + in + ", " + attribute(path + ".weight", b.weight) + ", " +
               attribute(path + ".bias", b.bias) + ", " + attribute(path + ".running_mean", b.running_mean) + ", " +
               attribute(path + ".running_var", b.running_var) + ", False, 0.0, " + eps.str() + ", False)");
  }

  std::string let(const std::string& expression) {
    const std::string name = "v" + std::to_string(next_++);
    body_ << "    " << name << " = " << expression << "\n";
    return name;
  }

  std::string text(const std::string& result, const std::string& type = "Tensor") const {
    return "def forward(self, x: Tensor) -> " + type + ":\n" + body_.str() + "    return " + result + "\n";
  }

 private:
  static std::string leaf(const std::string& path) { return path.substr(path.rfind('.') + 1); }

  std::string attribute(const std::string& path, const torch::Tensor& value) {
    std::string name = path;
    for (char& ch : name) ch = ch == '.' ? '_' : ch;
    if (!target_.hasattr(name)) target_.register_attribute(name, c10::TensorType::get(), value.detach().clone());
    return "self." + name;
  }

  torch::jit::Module& target_;
  std::ostringstream body_;
  int next_ = 0;
};

// A ResNet block (resnet.cc): conv-BatchNorm pairs with ReLU between them, the shortcut (downsample or
// identity), then ReLU of the sum.
std::string block(ForwardSource& src, nn::Module& blk, const std::string& path, const std::string& in) {
  auto children = blk.named_children();
  std::string x = in;
  for (int k = 1; children.contains("conv" + std::to_string(k)); ++k) {
    const std::string n = std::to_string(k);
    x = src.batch_norm(blk, path + ".bn" + n, src.conv(blk, path + ".conv" + n, x));
    if (children.contains("conv" + std::to_string(k + 1))) x = src.let("torch.relu(" + x + ")");
  }
  std::string shortcut = in;
  if (children.contains("downsample")) {
    auto& down = *children["downsample"];
    shortcut = src.batch_norm(down, path + ".downsample.1", src.conv(down, path + ".downsample.0", in));
  }
  return src.let("torch.relu(" + x + " + " + shortcut + ")");
}

// monodepth2's ConvBlock as depth_networks.cc has it: reflection pad 1, 3x3 convolution, ELU or not.
std::string conv3x3(ForwardSource& src, nn::ModuleList& decoder, size_t k, const std::string& in, bool elu) {
  const std::string padded = src.let("torch.reflection_pad2d(" + in + ", [1, 1, 1, 1])");
  const std::string y = src.conv(*decoder[k], "decoder." + std::to_string(k) + ".conv", padded);
  return elu ? src.let("torch.elu(" + y + ")") : y;
}

// The encoder's statements; -> its five feature maps, finest first.
std::vector<std::string> encoder_features(ForwardSource& src, DispResNet& disp) {
  auto& enc = *disp->encoder->encoder;
  const std::string e = "encoder.encoder";
  std::vector<std::string> features;
  features.push_back(src.let("torch.relu(" + src.batch_norm(enc, e + ".bn1", src.conv(enc, e + ".conv1", "x")) + ")"));
  std::string x = src.let("torch.max_pool2d(" + features.back() + ", [3, 3], [2, 2], [1, 1])");
  nn::Sequential* layers[] = {&enc.layer1, &enc.layer2, &enc.layer3, &enc.layer4};
  for (int l = 0; l < 4; ++l) {
    nn::Sequential& layer = *layers[l];
    for (size_t i = 0; i < layer->size(); ++i) {
      x = block(src, *layer[i], e + ".layer" + std::to_string(l + 1) + "." + std::to_string(i), x);
    }
    features.push_back(x);
  }
  return features;
}

// The whole eval-mode forward of DispResNetImpl (only the full-resolution disparity), prepacked.
torch::jit::Module prepacked_network(DispResNet& disp) {
  torch::jit::Module module("DispResNetInference");
  ForwardSource src(module);
  const std::vector<std::string> features = encoder_features(src, disp);
  nn::ModuleList& decoder = disp->decoder;
  std::string x = features[4];
  size_t k = 0;
  for (int i = 4; i >= 0; --i) {
    x = conv3x3(src, decoder, k++, x, true);
    x = src.let("torch.upsample_nearest2d(" + x + ", [" + x + ".size(2) * 2, " + x + ".size(3) * 2], 2.0, 2.0)");
    if (i > 0) x = src.let("torch.cat([" + x + ", " + features[static_cast<size_t>(i - 1)] + "], 1)");
    x = conv3x3(src, decoder, k++, x, true);
  }
  const std::string logits = conv3x3(src, decoder, 10, x, false);
  std::ostringstream disparity;
  disparity.precision(17);
  disparity << kDisparityScale << " * torch.sigmoid(" << logits << ") + " << kDisparityMin;
  module.define(src.text(src.let(disparity.str())));
  module.eval();
  torch::jit::Module frozen = torch::jit::freeze(module);
  return torch::jit::optimize_for_inference(frozen);
}

// The encoder alone, frozen (BatchNorm folded) but not converted to oneDNN's tensors, so that it keeps the
// channels-last layout of its input for the padded decoder.
torch::jit::Module frozen_encoder(DispResNet& disp) {
  torch::jit::Module module("DispResNetEncoderInference");
  ForwardSource src(module);
  const std::vector<std::string> features = encoder_features(src, disp);
  std::string tuple = features[0];
  for (size_t i = 1; i < features.size(); ++i) tuple += ", " + features[i];
  module.define(src.text("(" + tuple + ")", "Tuple[Tensor, Tensor, Tensor, Tensor, Tensor]"));
  module.eval();
  return torch::jit::freeze(module);
}

}  // namespace

FrozenDispNet::FrozenDispNet(DispResNet& disp, FrozenForm form)
    : form_(form), graph_(form == FrozenForm::prepacked ? prepacked_network(disp) : frozen_encoder(disp)) {
  if (form != FrozenForm::channels_last) return;
  decoder_ = decoder_convolutions(disp->decoder);
  for (auto* copies : {&decoder_.weight, &decoder_.bias}) {
    for (auto& t : *copies) t = t.detach().clone();
  }
}

torch::Tensor FrozenDispNet::forward(const torch::Tensor& normalized_rgb) {
  if (!normalized_rgb.device().is_cpu() || normalized_rgb.scalar_type() != torch::kFloat) {
    throw std::invalid_argument("FrozenDispNet: fp32 CPU input only");
  }
  if (form_ == FrozenForm::prepacked) return graph_.forward({normalized_rgb}).toTensor();
  const auto layout = at::MemoryFormat::ChannelsLast;
  const auto encoded = graph_.forward({normalized_rgb.contiguous(layout)}).toTuple();
  std::vector<torch::Tensor> features;
  for (const auto& f : encoded->elements()) features.push_back(f.toTensor());
  return padded_decoder_disparity(features, decoder_, layout);
}

}  // namespace dcuprl
