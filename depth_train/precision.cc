#include "depth_train/precision.h"

#include <ATen/autocast_mode.h>
#include <cpuid.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cstdlib>
#include <cstring>

#include "core/error.h"

namespace dcuprl {

Precision parse_precision(const std::string& name, const std::string& where) {
  if (name == "fp32") return Precision::fp32;
  if (name == "bf16") return Precision::bf16;
  throw InputError(where + ": '" + name + "': expected fp32 or bf16");
}

const char* precision_name(Precision p) { return p == Precision::bf16 ? "bf16" : "fp32"; }

bool cpu_has_bf16() {
  const char* forced = std::getenv("DCUPRL_FORCE_NO_BF16");
  if (forced != nullptr && std::strcmp(forced, "0") != 0 && *forced != '\0') return false;
#if defined(__x86_64__) || defined(__i386__)
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (__get_cpuid_max(0, nullptr) < 7) return false;
  __cpuid_count(7, 0, eax, ebx, ecx, edx);
  const bool amx_bf16 = (edx >> 22) & 1u;
  const unsigned max_subleaf = eax;
  bool avx512_bf16 = false;
  if (max_subleaf >= 1) {
    __cpuid_count(7, 1, eax, ebx, ecx, edx);
    avx512_bf16 = (eax >> 5) & 1u;
  }
  return avx512_bf16 || amx_bf16;
#else
  return false;
#endif
}

Precision resolve_precision(Precision requested, const std::string& device) {
  if (requested == Precision::fp32) return requested;
  if (device == "cuda" || (device == "auto" && torch::cuda::is_available())) {
    if (!torch::cuda::is_available()) {
      spdlog::warn("precision bf16: no CUDA device; running fp32");
      return Precision::fp32;
    }
    try {  // cards before compute capability 8.0 have no bf16 matrix products
      const torch::Tensor x = torch::ones({8, 8}, torch::TensorOptions().device(torch::kCUDA).dtype(torch::kBFloat16));
      (void)x.matmul(x).sum().item<float>();
      return requested;
    } catch (const std::exception& e) {
      spdlog::warn("precision bf16: this CUDA device has no bf16 matrix products ({}); running fp32", e.what());
      return Precision::fp32;
    }
  }
  if (cpu_has_bf16()) return requested;
  spdlog::warn("precision bf16: this CPU has no native bfloat16 (AVX512_BF16 or AMX-BF16); running fp32");
  return Precision::fp32;
}

AutocastGuard::AutocastGuard(Precision p, bool cuda) : active_(p == Precision::bf16), cuda_(cuda) {
  if (!active_) return;
  if (cuda_) {
    was_enabled_ = at::autocast::is_enabled();
    previous_dtype_ = static_cast<int>(at::autocast::get_autocast_gpu_dtype());
    at::autocast::set_autocast_gpu_dtype(at::kBFloat16);
    at::autocast::set_enabled(true);
  } else {
    was_enabled_ = at::autocast::is_cpu_enabled();
    previous_dtype_ = static_cast<int>(at::autocast::get_autocast_cpu_dtype());
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
    at::autocast::set_cpu_enabled(true);
  }
  at::autocast::increment_nesting();
}

AutocastGuard::~AutocastGuard() {
  if (!active_) return;
  if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  if (cuda_) {
    at::autocast::set_enabled(was_enabled_);
    at::autocast::set_autocast_gpu_dtype(static_cast<at::ScalarType>(previous_dtype_));
  } else {
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(static_cast<at::ScalarType>(previous_dtype_));
  }
}

}  // namespace dcuprl
