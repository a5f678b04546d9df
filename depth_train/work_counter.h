// The multiply-accumulates (MACs) of the convolutions and matrix products LibTorch runs while a WorkCounter
// lives, forward and backward, on any thread, per layer shape: the work that a roofline divides by the time.
// Everything else (activations, pads, warps, losses, the optimizer) is left out: it moves memory, it is not
// what the CPU's multiply units limit. LibTorch stays out of this header.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dcuprl {

struct LayerWork {
  std::string layer;  // what ran, with its shapes: "conv 3x3/1 64->64 at 32x40 x4", "matmul 128x1024 @ 1024x1024"
  bool convolution = false;  // a convolution (forward or backward) rather than a matrix product
  int64_t calls = 0;
  double macs = 0;  // over all its calls
};

struct WorkCount {
  double convolution_macs = 0, matmul_macs = 0;
  std::vector<LayerWork> layers;  // the most MACs first
  double macs() const { return convolution_macs + matmul_macs; }
};

// Counts through LibTorch's operator callbacks (RecordFunction): aten::convolution (N x Cout x Hout x Wout x
// Cin/groups x kh x kw), aten::convolution_backward (the same for each of the input and weight gradients it
// is asked for), aten::mm, addmm, bmm and baddbmm. Only the outermost of these is counted where one calls
// another. One counter at a time; it slows every operator call while it lives, so count on a call of its
// own, not on a timed one.
class WorkCounter {
 public:
  WorkCounter();
  ~WorkCounter();
  WorkCounter(const WorkCounter&) = delete;
  WorkCounter& operator=(const WorkCounter&) = delete;

  WorkCount count() const;  // so far
};

}  // namespace dcuprl
