// Weights in and out: torchvision's ResNet state_dicts and SC-SfMLearner's checkpoints load by name with
// every shape checked, and an exported model gives the same depth in Python. The Python cases need
// Debian's python3-torch and python3-torchvision (tools/setup.sh installs them) and are skipped without.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <torch/torch.h>

#include "../cli_runner.h"
#include "../input_error.h"
#include "depth_train/depth_model.h"
#include "depth_train/interchange.h"
#include "depth_train/model_file.h"
#include "depth_train/state_dict_file.h"
#include "depth_train/trainer.h"
#include "depth_train/weight_transfer.h"

namespace fs = std::filesystem;
using namespace dcuprl;
using namespace dcuprl::testing;

namespace {

const std::string kPython = "/usr/bin/python3";
const std::string kCase = std::string(DCUPRL_SOURCE_DIR) + "/tests/depth_train/python/scsfm_case.py";

bool python_torch_present() {
  return run_command(kPython + " -c 'import torch, torchvision' 2>/dev/null").exit_code == 0;
}

torch::Tensor tensor_named(const NamedTensors& tensors, const std::string& name) {
  for (const auto& [n, t] : tensors) {
    if (n == name) return t;
  }
  ADD_FAILURE() << "no tensor " << name;
  return {};
}

double max_relative_difference(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a - b).abs() / b.abs().clamp_min(1.0)).max().item<double>();
}

void expect_same_parameters(torch::nn::Module& a, torch::nn::Module& b) {
  const auto pa = a.named_parameters(), pb = b.named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  const auto ba = a.named_buffers(), bb = b.named_buffers();
  for (const auto& p : ba) EXPECT_TRUE(torch::equal(p.value(), bb[p.key()])) << p.key();
}

}  // namespace

// SC-SfMLearner's names, written and read back: every tensor lands where it came from, the heads beyond
// depth.scales are reported unused.
TEST(WeightTransfer, ScSfmCheckpointsRoundTripByName) {
  const std::string dir = fresh_dir("weights_round_trip");
  torch::manual_seed(1);
  DispResNet disp4(18, 4);
  PoseResNet pose;
  const NamedTensors disp_tensors = scsfm_disp_tensors(disp4);
  EXPECT_TRUE(tensor_named(disp_tensors, "decoder.decoder.0.conv.conv.weight").defined());   // an upconv
  EXPECT_TRUE(tensor_named(disp_tensors, "decoder.decoder.13.conv.weight").defined());       // the last head
  EXPECT_TRUE(tensor_named(disp_tensors, "encoder.encoder.layer4.1.bn2.running_var").defined());
  EXPECT_TRUE(tensor_named(scsfm_pose_tensors(pose), "decoder.net.3.weight").defined());
  write_state_dict(dir + "/dispnet.pth.tar", disp_tensors);
  write_state_dict(dir + "/exp_pose.pth.tar", scsfm_pose_tensors(pose));

  torch::manual_seed(2);
  DispResNet disp1(18, 1);
  PoseResNet pose2;
  const WeightTransfer t = load_scsfm_disp(dir + "/dispnet.pth.tar", disp1);
  EXPECT_EQ(t.unused.size(), 6u);  // heads 1-3, weight and bias each
  EXPECT_EQ(t.loaded, static_cast<int64_t>(disp1->named_parameters().size() + disp1->named_buffers().size()));
  load_scsfm_pose(dir + "/exp_pose.pth.tar", pose2);
  DispResNet disp4_again(18, 4);
  EXPECT_TRUE(load_scsfm_disp(dir + "/dispnet.pth.tar", disp4_again).unused.empty());
  expect_same_parameters(*disp4_again, *disp4);
  expect_same_parameters(*pose2, *pose);
}

// ImageNet weights for PoseNet's 6-channel conv1: the 3-channel kernel twice, halved, so a pair of the
// same image gives that image's features under the 3-channel weights.
TEST(WeightTransfer, PoseEncoderFromImageWeightsSeesAPairOfOneImageAsTheImage) {
  const std::string dir = fresh_dir("weights_pose_encoder");
  torch::manual_seed(4);
  ResNetEncoder rgb(18, 1);
  NamedTensors tensors;
  for (const auto& p : rgb->named_parameters()) tensors.emplace_back(p.key(), p.value());
  for (const auto& b : rgb->named_buffers()) tensors.emplace_back(b.key(), b.value());
  tensors.emplace_back("fc.weight", torch::zeros({1000, 512}));
  tensors.emplace_back("fc.bias", torch::zeros({1000}));
  write_state_dict(dir + "/resnet18.pth", tensors);
  ResNetEncoder pair(18, 2);
  const WeightTransfer t = load_torchvision_encoder(dir + "/resnet18.pth", pair, 2);
  EXPECT_EQ(t.unused, (std::vector<std::string>{"fc.bias", "fc.weight"}));
  rgb->eval();
  pair->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({2, 3, 64, 96});
  const auto one = rgb->forward(x), two = pair->forward(torch::cat({x, x}, 1));
  for (size_t i = 0; i < one.size(); ++i) EXPECT_LT(max_relative_difference(two[i], one[i]), 1e-5) << "feature " << i;
}

TEST(WeightTransfer, AWrongShapeOrAMissingTensorNamesTheFileAndTheTensor) {
  const std::string dir = fresh_dir("weights_errors");
  DispResNet disp(18, 1);
  NamedTensors tensors = scsfm_disp_tensors(disp);
  for (auto& [name, t] : tensors) {
    if (name == "decoder.decoder.3.conv.conv.weight") t = torch::zeros({7, 7, 3, 3});
  }
  write_state_dict(dir + "/shape.pth.tar", tensors);
  std::string msg = input_error_of([&] { load_scsfm_disp(dir + "/shape.pth.tar", disp); });
  EXPECT_NE(msg.find("shape.pth.tar"), std::string::npos) << msg;
  EXPECT_NE(msg.find("decoder.decoder.3.conv.conv.weight"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[7, 7, 3, 3]"), std::string::npos) << msg;

  tensors = scsfm_disp_tensors(disp);
  tensors.erase(tensors.begin() + 5);
  const std::string gone = scsfm_disp_tensors(disp)[5].first;
  write_state_dict(dir + "/missing.pth.tar", tensors);
  msg = input_error_of([&] { load_scsfm_disp(dir + "/missing.pth.tar", disp); });
  EXPECT_NE(msg.find("missing.pth.tar"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'" + gone + "'"), std::string::npos) << msg;

  // ResNet50 weights into a ResNet18 encoder: the first tensor whose shape differs.
  ResNetEncoder r50(50, 1), r18(18, 1);
  NamedTensors r50_tensors;
  for (const auto& p : r50->named_parameters()) r50_tensors.emplace_back(p.key(), p.value());
  for (const auto& b : r50->named_buffers()) r50_tensors.emplace_back(b.key(), b.value());
  write_state_dict(dir + "/resnet50.pth", r50_tensors);
  msg = input_error_of([&] { load_torchvision_encoder(dir + "/resnet50.pth", r18, 1); });
  EXPECT_NE(msg.find("resnet50.pth: tensor 'layer1.0.conv1.weight'"), std::string::npos) << msg;

  std::ofstream(dir + "/junk.pth") << "not a pickle";
  msg = input_error_of([&] { read_state_dict(dir + "/junk.pth"); });
  EXPECT_NE(msg.find("junk.pth"), std::string::npos) << msg;
  EXPECT_NE(msg.find("tools/torch_weights.py"), std::string::npos) << msg;
}

// import on a bad file: exit 2 naming it, and no model file.
TEST(WeightTransfer, ImportOfABadFileExitsNamingItAndWritesNothing) {
  const std::string dir = fresh_dir("weights_import_cli");
  std::ofstream(dir + "/dispnet.pth.tar") << "not a pickle";
  const CommandResult r = run_tool("depth_train", "import --registry " + dir + "/registry.sqlite --disp " + dir +
                                                      "/dispnet.pth.tar --out " + dir + "/model.pt");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("dispnet.pth.tar"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/model.pt"));
  EXPECT_FALSE(fs::exists(dir + "/model.pt.partial"));
}

// A ResNet18 state_dict as Python's torch.save writes it, through tools/torch_weights.py and import:
// the encoder's five feature maps are Python's.
TEST(WeightTransfer, TorchvisionWeightsGivePythonsEncoderFeatures) {
  if (!python_torch_present()) GTEST_SKIP() << "python3-torch or python3-torchvision absent (tools/setup.sh installs them)";
  const std::string dir = fresh_dir("weights_torchvision");
  CommandResult r = run_command(kPython + " " + kCase + " torchvision " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Python's own state_dict file is beyond LibTorch's unpickler; the converter makes it readable.
  EXPECT_NE(input_error_of([&] { read_state_dict(dir + "/resnet18.pth"); }).find("tools/torch_weights.py"), std::string::npos);
  r = run_command(kPython + " " + DCUPRL_SOURCE_DIR + "/tools/torch_weights.py " + dir + "/resnet18.pth " + dir + "/plain.pth");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_tool("depth_train", "import --registry " + dir + "/registry.sqlite --encoder-weights " + dir +
                                  "/plain.pth --out " + dir + "/init.pt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 unused: fc.bias, fc.weight"), std::string::npos) << r.output;

  DispResNet disp(18, 1);
  PoseResNet pose;
  load_depth_model(dir + "/init.pt", disp, &pose);
  const NamedTensors python = read_state_dict(dir + "/features.pth");
  disp->eval();
  torch::NoGradGuard no_grad;
  const auto features = disp->encoder->forward(tensor_named(python, "input"));
  ASSERT_EQ(features.size(), 5u);
  for (size_t i = 0; i < features.size(); ++i) {
    EXPECT_LT(max_relative_difference(features[i], tensor_named(python, "f" + std::to_string(i))), 1e-5) << "feature " << i;
  }
}

// export --format scsfm: SC-SfMLearner's DispResNet (module names as its code has them) loads the
// checkpoint, missing only what our model does not have, and its depth is our DepthModel's.
TEST(WeightTransfer, ExportedModelGivesOurDepthInPythonsDispResNet) {
  if (!python_torch_present()) GTEST_SKIP() << "python3-torch or python3-torchvision absent (tools/setup.sh installs them)";
  const std::string dir = fresh_dir("weights_export");
  torch::manual_seed(6);
  DispResNet disp(18, 1);
  PoseResNet pose;
  {
    torch::NoGradGuard no_grad;  // running statistics that are not the identity, so eval mode uses them
    for (auto& b : disp->named_buffers()) {
      if (b.key().find("running_mean") != std::string::npos) b.value().uniform_(-0.2, 0.2);
      if (b.key().find("running_var") != std::string::npos) b.value().uniform_(0.5, 1.5);
    }
  }
  DepthModelMeta meta;
  meta.width = 96;
  meta.height = 64;
  meta.scale = 3.5;
  meta.scale_kind = "fixed";
  save_depth_model(dir + "/model.pt", disp, pose, meta);
  CommandResult r = run_tool("depth_train", "export --registry " + dir + "/registry.sqlite --model " + dir +
                                                "/model.pt --format scsfm --out " + dir + "/scsfm");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const torch::Tensor frames = torch::randint(0, 256, {3, 64, 96, 3}, torch::kByte);
  write_state_dict(dir + "/frames.pth", {{"frames", frames}, {"unused", torch::zeros({1})}});
  r = run_command(kPython + " " + kCase + " disp " + dir + "/scsfm/dispnet_checkpoint.pth.tar " + dir + "/frames.pth " +
                  dir + "/python_depth.pth");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("missing: decoder.decoder.11.conv decoder.decoder.12.conv decoder.decoder.13.conv "
                          "encoder.encoder.fc unexpected: \n"),
            std::string::npos)
      << r.output;

  const auto model = DepthModel::load(dir + "/model.pt");
  torch::Tensor ours = torch::zeros({3, 64, 96});
  model->predict(frames.data_ptr<uint8_t>(), 3, 96, 64, ours.data_ptr<float>());
  const torch::Tensor python = tensor_named(read_state_dict(dir + "/python_depth.pth"), "depth");
  EXPECT_LT(max_relative_difference(ours, python), 1e-5);
}
