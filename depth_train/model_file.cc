#include "depth_train/model_file.h"

#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "depth_train/torch_file.h"

namespace dcuprl {
namespace {

constexpr const char* kFormat = "dcuprl.depth_model";
constexpr int kVersion = 1;

std::map<std::string, std::vector<int64_t>> shapes_of(torch::nn::Module& m) {
  std::map<std::string, std::vector<int64_t>> shapes;
  for (const auto& p : m.named_parameters()) shapes[p.key()] = p.value().sizes().vec();
  for (const auto& b : m.named_buffers()) shapes[b.key()] = b.value().sizes().vec();
  return shapes;
}

void load_checked(torch::serialize::InputArchive& root, const std::string& key, torch::nn::Module& module,
                  const std::string& path) {
  const auto expected = shapes_of(module);
  torch::serialize::InputArchive sub;
  try {
    if (!root.try_read(key, sub)) throw InputError(path + ": the model file has no '" + key + "' network");
    module.load(sub);
  } catch (const c10::Error& e) {
    throw InputError(path + ": '" + key + "' does not match this architecture: " + e.what_without_backtrace());
  }
  for (const auto& [name, shape] : shapes_of(module)) {
    if (expected.at(name) != shape) {
      throw InputError(path + ": " + key + "." + name + " has another shape than this architecture expects "
                       "(a checkpoint of another architecture?)");
    }
  }
}

}  // namespace

void save_depth_model(const std::string& path, DispResNet& disp, PoseResNet& pose, const DepthModelMeta& meta) {
  nlohmann::json j = {{"format", kFormat}, {"version", kVersion}, {"layers", meta.layers}, {"width", meta.width},
                      {"height", meta.height}, {"scale", meta.scale}, {"scale_kind", meta.scale_kind},
                      {"iterations", meta.iterations}, {"stage", meta.stage}, {"config", meta.config_json}};
  torch::serialize::OutputArchive root, disp_archive, pose_archive;
  disp->save(disp_archive);
  pose->save(pose_archive);
  root.write("disp", disp_archive);
  root.write("pose", pose_archive);
  root.write("meta", c10::IValue(j.dump()));
  save_torch_archive(root, path);
}

DepthModelMeta read_depth_model_meta(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such model file");
  torch::serialize::InputArchive root;
  c10::IValue meta_value;
  try {
    root.load_from(path);
    if (!root.try_read("meta", meta_value)) throw InputError(path + ": not a depth model (no 'meta' record)");
  } catch (const c10::Error& e) {
    throw InputError(path + ": not a LibTorch archive: " + e.what_without_backtrace());
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(meta_value.toStringRef());
  } catch (const std::exception&) {
    throw InputError(path + ": meta record is not JSON");
  }
  if (j.value("format", "") != kFormat) throw InputError(path + ": format is '" + j.value("format", "") + "', expected " + kFormat);
  if (j.value("version", 0) != kVersion) {
    throw InputError(path + ": " + kFormat + " version is " + std::to_string(j.value("version", 0)) + ", expected " +
                     std::to_string(kVersion));
  }
  DepthModelMeta m;
  m.layers = j.value("layers", 18);
  m.width = j.value("width", 160);
  m.height = j.value("height", 128);
  m.scale = j.value("scale", 1.0);
  m.scale_kind = j.value("scale_kind", "none");
  m.iterations = j.value("iterations", int64_t{0});
  m.stage = j.value("stage", "");
  m.config_json = j.value("config", "");
  return m;
}

int disparity_scales_of(const std::string& path) {
  read_depth_model_meta(path);
  torch::serialize::InputArchive root, disp, decoder, head;
  root.load_from(path);
  if (!root.try_read("disp", disp) || !disp.try_read("decoder", decoder)) {
    throw InputError(path + ": the model file has no 'disp' network with a decoder");
  }
  int scales = 0;
  while (scales < 4 && decoder.try_read(std::to_string(10 + scales), head)) ++scales;  // heads follow the 10 upconvs
  if (scales == 0) throw InputError(path + ": the DispResNet decoder has no disparity head");
  return scales;
}

DepthModelMeta load_depth_model(const std::string& path, DispResNet& disp, PoseResNet* pose) {
  const DepthModelMeta meta = read_depth_model_meta(path);
  const int built = disp->encoder->encoder->channels().back() == 512 ? 18 : 50;
  if (built != meta.layers) {
    throw InputError(path + ": a ResNet" + std::to_string(meta.layers) + " model, but this run builds ResNet" +
                     std::to_string(built) + " (depth.layers)");
  }
  torch::serialize::InputArchive root;
  root.load_from(path);
  load_checked(root, "disp", *disp, path);
  if (pose) load_checked(root, "pose", **pose, path);
  return meta;
}

}  // namespace dcuprl
