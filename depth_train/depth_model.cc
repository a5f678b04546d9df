#include "depth_train/depth_model.h"

#include <cstring>

#include "core/config.h"
#include "core/error.h"
#include "core/sha256.h"
#include "depth_train/frozen_disp_net.h"
#include "depth_train/model_file.h"
#include "depth_train/network_input.h"
#include "depth_train/torch_device.h"

namespace dcuprl {

const char* depth_graph_name(DepthGraph g) { return g == DepthGraph::frozen ? "frozen" : "eager"; }

DepthGraph read_depth_graph(const Config& config) {
  const std::string name = config.get<std::string>("depth.inference_graph", "eager");
  if (name == "eager") return DepthGraph::eager;
  if (name == "frozen") return DepthGraph::frozen;
  throw InputError(config.origin_of("depth.inference_graph") + ": depth.inference_graph: expected eager or frozen, found '" + name + "'");
}

struct DepthModel::Impl {
  DispResNet disp{nullptr};
  std::unique_ptr<FrozenDispNet> frozen;  // graph frozen: runs instead of disp
  DepthModelMeta meta;
  torch::Device device{torch::kCPU};
  int max_batch = 32;
  Precision precision = Precision::fp32;
  DepthGraph graph = DepthGraph::eager;
  std::string sha256, path;
  torch::Tensor input;  // [max_batch,h,w,3] uint8 at the frame size of the last predict() call, reused
};

DepthModel::DepthModel() : impl_(std::make_unique<Impl>()) {}
DepthModel::~DepthModel() = default;

std::unique_ptr<DepthModel> DepthModel::load(const std::string& path, const std::string& device, int max_batch,
                                             Precision precision, DepthGraph graph) {
  if (graph == DepthGraph::frozen && (precision != Precision::fp32 || torch_device(device).is_cuda())) {
    throw InputError(path + ": depth.inference_graph frozen runs fp32 on the CPU only (asked: " + precision_name(precision) +
                     " on " + device + ")");
  }
  std::unique_ptr<DepthModel> model(new DepthModel());
  Impl& m = *model->impl_;
  const DepthModelMeta meta = read_depth_model_meta(path);
  m.disp = DispResNet(meta.layers, 1);
  m.meta = load_depth_model(path, m.disp, nullptr);
  m.device = torch_device(device);
  m.disp->to(m.device);
  m.disp->eval();
  m.max_batch = std::max(1, max_batch);
  m.precision = precision;
  m.graph = graph;
  if (graph == DepthGraph::frozen) m.frozen = std::make_unique<FrozenDispNet>(m.disp, FrozenDispNet::form_for_batch(m.max_batch));
  m.sha256 = sha256_file(path);
  m.path = path;
  return model;
}

int DepthModel::width() const { return impl_->meta.width; }
int DepthModel::height() const { return impl_->meta.height; }
double DepthModel::scale() const { return impl_->meta.scale; }
const std::string& DepthModel::scale_kind() const { return impl_->meta.scale_kind; }
const std::string& DepthModel::sha256() const { return impl_->sha256; }
const std::string& DepthModel::path() const { return impl_->path; }
Precision DepthModel::precision() const { return impl_->precision; }
DepthGraph DepthModel::graph() const { return impl_->graph; }

void DepthModel::predict(const uint8_t* rgb, int64_t n, int frame_width, int frame_height, float* depth) const {
  Impl& m = *impl_;  // forward() is not const in LibTorch; inference changes no state
  const int64_t h = frame_height, w = frame_width, B = m.max_batch;
  if (!m.input.defined() || m.input.size(1) != h || m.input.size(2) != w) m.input = torch::zeros({B, h, w, 3}, torch::kByte);
  torch::NoGradGuard no_grad;
  for (int64_t start = 0; start < n; start += B) {
    const int64_t count = std::min(B, n - start);
    // A fixed batch size (zero-padded): the same frame gives the same bits alone and in a batch.
    const size_t frame_bytes = static_cast<size_t>(h * w * 3);
    uint8_t* in = m.input.data_ptr<uint8_t>();
    std::memcpy(in, rgb + start * h * w * 3, static_cast<size_t>(count) * frame_bytes);
    std::memset(in + static_cast<size_t>(count) * frame_bytes, 0, static_cast<size_t>(B - count) * frame_bytes);
    torch::Tensor disparity;
    {
      const AutocastGuard autocast(m.precision, m.device.is_cuda());
      const torch::Tensor frames = m.input.to(m.device).permute({0, 3, 1, 2});
      disparity = m.frozen ? frame_disparity([&](const torch::Tensor& x) { return m.frozen->forward(x); }, frames,
                                             m.meta.height, m.meta.width)
                           : frame_disparity(m.disp, frames, m.meta.height, m.meta.width);
    }
    disparity = disparity.to(torch::kFloat);
    torch::Tensor metric = (m.meta.scale / disparity).slice(0, 0, count).to(torch::kCPU).contiguous();
    std::memcpy(depth + start * h * w, metric.data_ptr<float>(), static_cast<size_t>(count * h * w) * sizeof(float));
  }
}

}  // namespace dcuprl
