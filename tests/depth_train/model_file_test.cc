// The depth model file: another architecture is an error naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <torch/torch.h>

#include "../cli_runner.h"
#include "../input_error.h"
#include "core/error.h"
#include "core/sha256.h"
#include "depth_train/adam_file.h"
#include "depth_train/depth_model.h"
#include "depth_train/model_file.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

TEST(ModelFile, ACheckpointOfAnotherArchitectureIsAnError) {
  const std::string dir = fresh_dir("model_arch");
  DispResNet disp18(18, 1);
  PoseResNet pose;
  DepthModelMeta meta;
  save_depth_model(dir + "/r18.pt", disp18, pose, meta);
  DispResNet disp50(50, 1);
  std::string msg = input_error_of([&] { load_depth_model(dir + "/r18.pt", disp50, nullptr); });
  EXPECT_NE(msg.find("r18.pt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ResNet18"), std::string::npos) << msg;
  // A file that claims ResNet18 but holds other shapes is caught tensor by tensor.
  meta.layers = 18;
  DispResNet disp18b(18, 1);
  disp18b->encoder->encoder->conv1->weight.set_data(torch::zeros({64, 3, 5, 5}));
  save_depth_model(dir + "/odd.pt", disp18b, pose, meta);
  DispResNet fresh(18, 1);
  msg = input_error_of([&] { load_depth_model(dir + "/odd.pt", fresh, nullptr); });
  EXPECT_NE(msg.find("conv1.weight"), std::string::npos) << msg;
  std::ofstream(dir + "/junk.pt") << "not a model";
  EXPECT_NE(input_error_of([&] { read_depth_model_meta(dir + "/junk.pt"); }).find("junk.pt"), std::string::npos);
}

// Adam's file by parameter position: two optimizers with the same state (at different addresses) write the
// same bytes, and a loaded one steps as the saved one would.
TEST(AdamFile, SameStateSameBytesAndARoundTripStepsTheSame) {
  const std::string dir = ::testing::TempDir();
  auto make = [](std::vector<torch::Tensor>& params) {
    torch::manual_seed(5);
    params = {torch::randn({3, 2}, torch::requires_grad()), torch::randn({4}, torch::requires_grad()),
              torch::randn({2}, torch::requires_grad())};
    auto adam = std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{params[0], params[1]},
                                                     torch::optim::AdamOptions(0.01).amsgrad(true));
    adam->add_param_group(torch::optim::OptimizerParamGroup({params[2]}, std::make_unique<torch::optim::AdamOptions>(0.5)));
    for (int k = 0; k < 3; ++k) {
      adam->zero_grad();
      (params[0].sum() * 2 + params[1].pow(2).sum()).backward();  // params[2] gets no gradient: no state
      adam->step();
    }
    return adam;
  };
  std::vector<torch::Tensor> pa, pb;
  auto a = make(pa);
  auto b = make(pb);
  save_adam(*a, dir + "/adam_a.pt");
  save_adam(*b, dir + "/adam_b.pt");
  EXPECT_EQ(sha256_file(dir + "/adam_a.pt"), sha256_file(dir + "/adam_b.pt"));

  std::vector<torch::Tensor> pc;
  auto c = make(pc);
  {
    torch::NoGradGuard no_grad;
    for (size_t i = 0; i < pc.size(); ++i) pc[i].copy_(pa[i]);
  }
  c->state().clear();
  load_adam(*c, dir + "/adam_a.pt", torch::kCPU);
  for (auto* pair : {&pa, &pc}) {
    auto& opt = pair == &pa ? *a : *c;
    opt.zero_grad();
    ((*pair)[0].sum() * 2 + (*pair)[1].pow(2).sum() + (*pair)[2].sum()).backward();
    opt.step();
  }
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pc[i])) << "parameter " << i;

  std::vector<torch::Tensor> pd = {torch::randn({5}, torch::requires_grad())};
  torch::optim::Adam other(pd, torch::optim::AdamOptions(0.01));
  EXPECT_THROW(load_adam(other, dir + "/adam_a.pt", torch::kCPU), InputError);
}
