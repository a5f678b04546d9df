// Numeric precision of the networks' convolutions and matrix products: fp32, or bf16 through LibTorch's
// autocast (weights, optimizer state, losses and everything autocast keeps in fp32 stay fp32). bf16 needs
// hardware support: AVX-512 BF16 or AMX on the CPU (oneDNN's bf16 kernels), compute capability 8.0 on
// CUDA; elsewhere resolve_precision() says so and falls back to fp32. LibTorch stays out of this header.
#pragma once
#include <string>

namespace dcuprl {

class Config;

enum class Precision { fp32, bf16 };

// "fp32" | "bf16"; InputError naming `where` (a config key or an option) otherwise.
Precision parse_precision(const std::string& name, const std::string& where);
const char* precision_name(Precision p);

// The config key's value (default fp32); InputError naming the key and its origin otherwise.
Precision read_precision(const Config& config, const std::string& key);

// The CPU's native bf16 support (CPUID: AVX512_BF16 or AMX-BF16). DCUPRL_FORCE_NO_BF16=1 in the
// environment makes it false, so the fallback can be tested on any machine.
bool cpu_has_bf16();

// The precision a run gets on `device` (cpu | cuda | auto): bf16 where the hardware has it, else fp32 with a
// warning saying why.
Precision resolve_precision(Precision requested, const std::string& device);

// A stage's precision: `flag` (its --precision; empty: none) overrides the config key `key` (default fp32),
// resolved for `device`; the configuration is left holding what will run (fp32 after a fallback), so the
// run records the precision it ran with.
Precision configured_precision(Config& config, const std::string& key, const std::string& flag, const std::string& device);

// Autocast to bf16 on `device` for the guard's lifetime when p is bf16; nothing when fp32. Nests; the
// previous state is restored and the cast cache cleared on the way out.
class AutocastGuard {
 public:
  AutocastGuard(Precision p, bool cuda);
  ~AutocastGuard();
  AutocastGuard(const AutocastGuard&) = delete;
  AutocastGuard& operator=(const AutocastGuard&) = delete;

 private:
  bool active_ = false, cuda_ = false, was_enabled_ = false;
  int previous_dtype_ = 0;
};

}  // namespace dcuprl
