// The depth model file: another architecture is an error naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../cli_runner.h"
#include "../input_error.h"
#include "core/error.h"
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
