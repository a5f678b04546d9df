// Precision: fp32 | bf16 parsing, the hardware check and its forced fallback, the autocast guard, and
// DepthModel in bf16 against fp32 on rendered stage1 frames.
#include <gtest/gtest.h>

#include <ATen/autocast_mode.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "../cli_runner.h"
#include "../input_error.h"
#include "collected_stage1.h"
#include "core/config.h"
#include "depth_train/depth_model.h"
#include "depth_train/frame_store.h"
#include "depth_train/model_file.h"
#include "depth_train/precision.h"

using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

// DCUPRL_FORCE_NO_BF16=1 for the scope, and the warnings spdlog writes meanwhile.
class ForcedFallback {
 public:
  ForcedFallback() : previous_(spdlog::default_logger()) {
    setenv("DCUPRL_FORCE_NO_BF16", "1", 1);
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(log_)));
  }
  ~ForcedFallback() {
    unsetenv("DCUPRL_FORCE_NO_BF16");
    spdlog::set_default_logger(previous_);
  }
  std::string log() const { return log_.str(); }

 private:
  std::ostringstream log_;
  std::shared_ptr<spdlog::logger> previous_;
};

}  // namespace

TEST(Precision, ParsesTheTwoNamesAndNamesTheKeyOtherwise) {
  EXPECT_EQ(parse_precision("fp32", "k"), Precision::fp32);
  EXPECT_EQ(parse_precision("bf16", "k"), Precision::bf16);
  EXPECT_STREQ(precision_name(Precision::bf16), "bf16");
  EXPECT_NE(input_error_of([] { parse_precision("fp16", "profile.yaml: depth.precision"); }).find("depth.precision: 'fp16'"),
            std::string::npos);
}

TEST(Precision, ForcedFallbackRunsFp32AndSaysSo) {
  ForcedFallback forced;
  EXPECT_FALSE(cpu_has_bf16());
  EXPECT_EQ(resolve_precision(Precision::bf16, "cpu"), Precision::fp32);
  EXPECT_NE(forced.log().find("no native bfloat16"), std::string::npos) << forced.log();
  EXPECT_EQ(resolve_precision(Precision::fp32, "cpu"), Precision::fp32);
  // The configuration is left holding what runs, so the run records fp32.
  Config config = Config::from_text("rl:\n  precision: bf16\n", "profile.yaml");
  EXPECT_EQ(configured_precision(config, "rl.precision", "", "cpu"), Precision::fp32);
  EXPECT_EQ(config.get<std::string>("rl.precision", ""), "fp32");
}

TEST(Precision, TheFlagOverridesTheConfigKey) {
  Config config = Config::from_text("evaluate:\n  precision: bf16\n", "profile.yaml");
  EXPECT_EQ(configured_precision(config, "evaluate.precision", "fp32", "cpu"), Precision::fp32);
  EXPECT_EQ(config.get<std::string>("evaluate.precision", ""), "fp32");
  Config bad = Config::from_text("", "profile.yaml");
  EXPECT_NE(input_error_of([&] { configured_precision(bad, "depth.precision", "half", "cpu"); }).find("depth.precision"),
            std::string::npos);
}

TEST(Precision, AutocastGuardNestsAndRestores) {
  ASSERT_FALSE(at::autocast::is_cpu_enabled());
  {
    const AutocastGuard outer(Precision::bf16, false);
    EXPECT_TRUE(at::autocast::is_cpu_enabled());
    EXPECT_EQ(at::autocast::get_autocast_cpu_dtype(), at::kBFloat16);
    {
      const AutocastGuard inner(Precision::bf16, false);
      EXPECT_TRUE(at::autocast::is_cpu_enabled());
    }
    EXPECT_TRUE(at::autocast::is_cpu_enabled()) << "the inner guard restores the outer's state";
    const torch::Tensor y = torch::nn::functional::linear(torch::ones({2, 3}), torch::ones({4, 3}));
    EXPECT_EQ(y.scalar_type(), torch::kBFloat16);
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  {
    const AutocastGuard fp32(Precision::fp32, false);
    EXPECT_FALSE(at::autocast::is_cpu_enabled());
  }
}

// The tolerance: bf16 keeps 8 bits of mantissa (a relative step of 0.4 %) for each convolution's inputs;
// through the 18-layer network the depth moved by 0.41 % at the median pixel and 0.75 % at the worst of
// 3 x 20,480 (this network and frames, AMD EPYC with AVX512_BF16, 2026-12-18), so the bounds are 2 % and
// 5 %, against a pixel-to-pixel spread of depth of tens of percent. The same frames give the same bits
// twice in bf16.
TEST(Precision, Bf16DepthMatchesFp32OnRenderedFramesWithinTolerance) {
  if (!cpu_has_bf16()) GTEST_SKIP() << "this CPU has no native bf16; the fallback is tested above";
  const std::string dir = fresh_dir("precision_depth");
  torch::manual_seed(5);
  DispResNet disp(18, 1);
  PoseResNet pose;
  save_depth_model(dir + "/m.pt", disp, pose, DepthModelMeta());
  auto fp32 = DepthModel::load(dir + "/m.pt", "cpu", 3, Precision::fp32);
  auto bf16 = DepthModel::load(dir + "/m.pt", "cpu", 3, Precision::bf16);
  EXPECT_EQ(bf16->precision(), Precision::bf16);
  auto store = open_frame_store(collected_stage1());
  const size_t pixels = 160 * 128;
  std::vector<uint8_t> frames(3 * pixels * 3);
  for (int k = 0; k < 3; ++k) store->read_rgb(k, 5, frames.data() + k * pixels * 3);
  std::vector<float> a(3 * pixels), b(3 * pixels), again(3 * pixels);
  fp32->predict(frames.data(), 3, 160, 128, a.data());
  bf16->predict(frames.data(), 3, 160, 128, b.data());
  bf16->predict(frames.data(), 3, 160, 128, again.data());
  EXPECT_EQ(b, again);
  std::vector<double> rel(a.size());
  for (size_t i = 0; i < a.size(); ++i) rel[i] = std::abs(static_cast<double>(b[i]) - a[i]) / a[i];
  EXPECT_NE(a, b) << "bf16 ran as fp32";
  std::nth_element(rel.begin(), rel.begin() + static_cast<long>(rel.size() / 2), rel.end());
  const double median = rel[rel.size() / 2];
  const double worst = *std::max_element(rel.begin(), rel.end());
  EXPECT_LT(median, 0.02) << "median relative depth difference " << median;
  EXPECT_LT(worst, 0.05) << "largest relative depth difference " << worst;
  std::printf("bf16 vs fp32 depth: median relative difference %.4f, largest %.4f\n", median, worst);
}
