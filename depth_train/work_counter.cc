#include "depth_train/work_counter.h"

#include <ATen/record_function.h>
#include <torch/torch.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>

namespace dcuprl {
namespace {

struct Tally {
  std::mutex mutex;
  std::map<std::string, LayerWork> layers;
};

std::atomic<Tally*> active{nullptr};
thread_local int counted_depth = 0;  // counted operators open on this thread (one inside another: not again)

// A convolution's int[] argument (stride, padding, dilation) for the two spatial dimensions; SymInt[] ones
// hold plain ints on the CPU and on CUDA alike. One value stands for both, as aten::convolution reads it:
// at::conv2d's defaults pass [1], [0], [1], and only nn::Conv2d expands them to two.
std::array<int64_t, 2> spatial_pair(const c10::IValue& v) {
  std::vector<int64_t> out;
  if (v.isIntList()) {
    out = v.toIntVector();
  } else {
    for (const c10::IValue& e : v.toListRef()) out.push_back(e.isInt() ? e.toInt() : e.toSymInt().expect_int());
  }
  if (out.size() == 1) return {out[0], out[0]};
  if (out.size() != 2) throw std::logic_error("WorkCounter: a 2-d convolution argument of " + std::to_string(out.size()) + " values");
  return {out[0], out[1]};
}

std::string dims(c10::IntArrayRef s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "x" : "") + std::to_string(s[i]);
  return out;
}

void add(Tally& tally, const std::string& layer, bool convolution, double macs) {
  std::lock_guard<std::mutex> lock(tally.mutex);
  LayerWork& w = tally.layers[layer];
  w.layer = layer;
  w.convolution = convolution;
  w.calls += 1;
  w.macs += macs;
}

// Per sample: kh x kw x Cin/groups MACs for each output value of each output channel.
std::string conv_name(const at::Tensor& weight, int64_t stride, int64_t cin, int64_t cout, int64_t h, int64_t w,
                      int64_t n) {
  return std::to_string(weight.size(2)) + "x" + std::to_string(weight.size(3)) + "/" + std::to_string(stride) + " " +
         std::to_string(cin) + "->" + std::to_string(cout) + " at " + std::to_string(h) + "x" + std::to_string(w) +
         " x" + std::to_string(n);
}

void count_convolution(Tally& tally, c10::ArrayRef<const c10::IValue> in) {
  // (input, weight, bias, stride, padding, dilation, transposed, output_padding, groups)
  const at::Tensor x = in[0].toTensor(), weight = in[1].toTensor();
  if (x.dim() != 4) return;  // 1-d and 3-d convolutions: none in these networks
  const std::array<int64_t, 2> stride = spatial_pair(in[3]), padding = spatial_pair(in[4]), dilation = spatial_pair(in[5]);
  const bool transposed = in[6].toBool();
  const int64_t groups = in[8].toInt(), n = x.size(0);
  const int64_t kh = weight.size(2), kw = weight.size(3);
  if (transposed) {  // weight [Cin, Cout/groups, kh, kw]: every input value spreads over kh x kw x Cout/groups
    const double macs = static_cast<double>(x.numel()) * static_cast<double>(weight.size(1) * kh * kw);
    add(tally, "conv-transposed " + conv_name(weight, stride[0], x.size(1), weight.size(1) * groups, x.size(2), x.size(3), n),
        true, macs);
    return;
  }
  const int64_t ho = (x.size(2) + 2 * padding[0] - dilation[0] * (kh - 1) - 1) / stride[0] + 1;
  const int64_t wo = (x.size(3) + 2 * padding[1] - dilation[1] * (kw - 1) - 1) / stride[1] + 1;
  const int64_t cout = weight.size(0);
  const double macs = static_cast<double>(n * cout * ho * wo) * static_cast<double>(weight.size(1) * kh * kw);
  add(tally, "conv " + conv_name(weight, stride[0], x.size(1), cout, ho, wo, n), true, macs);
}

void count_convolution_backward(Tally& tally, c10::ArrayRef<const c10::IValue> in) {
  // (grad_output, input, weight, bias_sizes, stride, padding, dilation, transposed, output_padding, groups,
  //  output_mask[3]): the input gradient and the weight gradient each cost the forward's MACs.
  const at::Tensor grad = in[0].toTensor(), x = in[1].toTensor(), weight = in[2].toTensor();
  if (grad.dim() != 4 || in[7].toBool()) return;
  const std::array<int64_t, 2> stride = spatial_pair(in[4]);
  const c10::List<bool> mask = in[10].toBoolList();
  const int64_t passes = (mask.get(0) ? 1 : 0) + (mask.get(1) ? 1 : 0);
  if (passes == 0) return;
  const double forward = static_cast<double>(grad.numel()) * static_cast<double>(weight.size(1) * weight.size(2) * weight.size(3));
  const char* which = passes == 2 ? " (input + weight grads)" : mask.get(0) ? " (input grad)" : " (weight grad)";
  add(tally, "conv backward " + conv_name(weight, stride[0], x.size(1), weight.size(0), grad.size(2), grad.size(3), grad.size(0)) + which,
      true, forward * static_cast<double>(passes));
}

// mm(a, b), addmm(c, a, b), bmm(a, b), baddbmm(c, a, b): a [.., n, k] times b [.., k, m].
void count_matmul(Tally& tally, const at::Tensor& a, const at::Tensor& b) {
  const int64_t batch = a.dim() == 3 ? a.size(0) : 1;
  const int64_t n = a.size(-2), k = a.size(-1), m = b.size(-1);
  add(tally, "matmul " + (batch > 1 ? std::to_string(batch) + " x " : std::string()) + dims({n, k}) + " @ " + dims({k, m}),
      false, static_cast<double>(batch * n) * static_cast<double>(k * m));
}

struct Counted : at::ObserverContext {};

std::unique_ptr<at::ObserverContext> on_start(const at::RecordFunction& fn) {
  Tally* tally = active.load();
  if (!tally) return nullptr;
  const char* name = fn.name();
  const bool conv = std::strcmp(name, "aten::convolution") == 0;
  const bool conv_backward = std::strcmp(name, "aten::convolution_backward") == 0;
  const bool mm = std::strcmp(name, "aten::mm") == 0 || std::strcmp(name, "aten::bmm") == 0;
  const bool addmm = std::strcmp(name, "aten::addmm") == 0 || std::strcmp(name, "aten::baddbmm") == 0;
  if (!conv && !conv_backward && !mm && !addmm) return nullptr;
  if (counted_depth++ == 0) {
    const c10::ArrayRef<const c10::IValue> in = fn.inputs();
    if (conv) count_convolution(*tally, in);
    if (conv_backward) count_convolution_backward(*tally, in);
    if (mm) count_matmul(*tally, in[0].toTensor(), in[1].toTensor());
    if (addmm) count_matmul(*tally, in[1].toTensor(), in[2].toTensor());
  }
  return std::make_unique<Counted>();
}

void on_end(const at::RecordFunction&, at::ObserverContext* context) {
  if (context) --counted_depth;
}

struct Registration {
  std::unique_ptr<Tally> tally;
  at::CallbackHandle handle = 0;
};
Registration registration;
std::mutex registration_mutex;

}  // namespace

WorkCounter::WorkCounter() {
  std::lock_guard<std::mutex> lock(registration_mutex);
  if (registration.tally) throw std::logic_error("WorkCounter: one counter at a time");
  registration.tally = std::make_unique<Tally>();
  active.store(registration.tally.get());
  registration.handle = at::addGlobalCallback(
      at::RecordFunctionCallback(on_start, on_end).needsInputs(true).scopes({at::RecordScope::FUNCTION}));
}

WorkCounter::~WorkCounter() {
  std::lock_guard<std::mutex> lock(registration_mutex);
  at::removeCallback(registration.handle);
  active.store(nullptr);
  registration.tally.reset();
}

WorkCount WorkCounter::count() const {
  WorkCount out;
  Tally& tally = *registration.tally;
  std::lock_guard<std::mutex> lock(tally.mutex);
  for (const auto& [name, w] : tally.layers) {
    (w.convolution ? out.convolution_macs : out.matmul_macs) += w.macs;
    out.layers.push_back(w);
  }
  std::stable_sort(out.layers.begin(), out.layers.end(), [](const LayerWork& a, const LayerWork& b) { return a.macs > b.macs; });
  return out;
}

}  // namespace dcuprl
