#include "depth_train/trainer.h"

#include <ATen/Parallel.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/registry.h"
#include "core/sha256.h"
#include "core/signals.h"
#include "core/step_csv.h"
#include "core/tensorboard_events.h"
#include "core/threads.h"
#include "depth_train/adam_file.h"
#include "depth_train/depth_metrics.h"
#include "depth_train/depth_sample_image.h"
#include "depth_train/losses.h"
#include "depth_train/model_file.h"
#include "depth_train/network_input.h"
#include "depth_train/snippet_dataset.h"
#include "depth_train/snippet_objective.h"
#include "depth_train/torch_device.h"
#include "depth_train/adam_file.h"
#include "depth_train/torch_file.h"

namespace fs = std::filesystem;

namespace dcuprl {

TrainSettings read_train_settings(const Config& c, const std::string& stage) {
  TrainSettings s;
  s.stage = stage;
  const std::string p = "depth." + stage + ".";
  s.iterations = c.get_in_range<int64_t>(p + "iterations", s.iterations, 1, 1e9);
  s.learning_rate = c.get_in_range<double>(p + "learning_rate", s.learning_rate, 0, 1, true);
  s.pose_learning_rate_factor = c.get_in_range<double>("depth.pose_learning_rate_factor", s.pose_learning_rate_factor, 0, 1e4);
  s.pose_head_learning_rate_factor =
      c.get_in_range<double>("depth.pose_head_learning_rate_factor", s.pose_head_learning_rate_factor, 0, 1e4);
  s.batch_size = c.get_in_range<int>("depth.batch_size", s.batch_size, 1, 4096);
  s.stride = c.get_in_range<int>("depth.stride", s.stride, 1, 1000);
  s.scales = c.get_in_range<int>("depth.scales", s.scales, 1, 4);
  s.layers = c.get<int>("depth.layers", s.layers);
  s.width = c.get_in_range<int>("depth.width", s.width, 32, 4096);
  s.height = c.get_in_range<int>("depth.height", s.height, 32, 4096);
  s.val_fraction = c.get_in_range<double>("depth.val_fraction", s.val_fraction, 0, 0.9);
  s.checkpoint_every = c.get_in_range<int64_t>("depth.checkpoint_every", s.checkpoint_every, 1, 1e9);
  s.log_every = c.get_in_range<int64_t>("depth.log_every", s.log_every, 1, 1e9);
  s.augment = c.get<bool>("depth.augment", s.augment);
  s.photometric_weight = c.get_in_range<double>("depth.photometric_weight", s.photometric_weight, 0, 1e3);
  s.smoothness_weight = c.get_in_range<double>("depth.smoothness_weight", s.smoothness_weight, 0, 1e3);
  s.geometry_weight = c.get_in_range<double>("depth.geometry_weight", s.geometry_weight, 0, 1e3);
  s.best_reference = c.get<bool>("depth.best_reference", s.best_reference);
  s.supervision_weight = c.get_in_range<double>(p + "supervision", s.supervision_weight, 0, 1e3);
  s.pose_warmup = c.get_in_range<int64_t>(p + "pose_warmup", s.pose_warmup, 0, 1e9);  // iterations; 0 = off
  s.pose_regression = c.get_in_range<int64_t>(p + "pose_regression", s.pose_warmup, 0, 1e9);
  if (s.pose_regression < s.pose_warmup) {
    throw InputError(c.origin_of(p + "pose_regression") + ": " + p + "pose_regression (" + std::to_string(s.pose_regression) +
                     ") below " + p + "pose_warmup (" + std::to_string(s.pose_warmup) +
                     "): the warm start regresses PoseNet throughout");
  }
  s.pose_regression_alone = c.get<bool>("depth.pose_regression_alone", s.pose_regression_alone);
  s.pose_adam_reset = c.get<bool>("depth.pose_adam_reset", s.pose_adam_reset);
  s.pose_warmup_translation_scale =
      c.get_in_range<double>("depth.pose_warmup_translation_scale", s.pose_warmup_translation_scale, 0, 1e3, true);
  s.warmup_trains_pose_net = c.get<bool>("depth.warmup_trains_pose_net", s.warmup_trains_pose_net);
  if (!s.warmup_trains_pose_net && s.pose_warmup < s.iterations) {
    throw InputError(c.origin_of("depth.warmup_trains_pose_net") + ": depth.warmup_trains_pose_net: false needs " + p +
                     "pose_warmup >= " + p + "iterations (" + std::to_string(s.iterations) +
                     "): after the warm start PoseNet drives the warp, and it would be untrained");
  }
  s.precision = read_precision(c, "depth.precision");
  s.joint_passes = c.get<bool>("depth.joint_passes", s.joint_passes);
  s.scale = c.get<std::string>("depth.scale", s.scale);
  s.fixed_scale = c.get_in_range<double>("depth.fixed_scale", s.fixed_scale, 0, 1e4, true);
  s.calibration_frames = c.get_in_range<int>("depth.calibration_frames", s.calibration_frames, 1, 1e7);
  s.snapshot_every = c.get_in_range<int64_t>("depth.snapshot_every", s.snapshot_every, 0, 1e9);
  s.selection.min_translation_m = c.get_in_range<double>("depth.select.min_translation_m", s.selection.min_translation_m, 0, 1e3);
  s.selection.max_rotation_rad = c.get_in_range<double>("depth.select.max_rotation_rad", s.selection.max_rotation_rad, 0, 10);  // 0 = off
  if (s.layers != 18 && s.layers != 50) throw InputError(c.origin_of("depth.layers") + ": depth.layers: 18 or 50");
  if (s.width % 32 != 0 || s.height % 32 != 0) {
    throw InputError(c.origin_of("depth.width") + ": depth.width/height: multiples of 32, found " + std::to_string(s.width) +
                     " x " + std::to_string(s.height));
  }
  if (s.scale != "gt_median" && s.scale != "none" && s.scale != "fixed") {
    throw InputError(c.origin_of("depth.scale") + ": depth.scale: gt_median, none or fixed, found '" + s.scale + "'");
  }
  return s;
}

namespace {

struct Networks {
  DispResNet disp;
  PoseResNet pose;
};

// Predictions for calibration: ground truth and predicted depth (1 / disparity) on evenly spaced frames.
double calibrate(const SnippetDataset& data, DispResNet& disp, int max_frames, const TrainSettings& s,
                 const torch::Device& device) {
  std::vector<std::vector<float>> gt, pred;
  std::vector<std::pair<int, int>> seqs;
  for (size_t st = 0; st < data.stores().size(); ++st) {
    for (size_t i = 0; i < data.stores()[st]->sequences().size(); ++i) {
      if (data.stores()[st]->sequences()[i].has_depth) seqs.push_back({static_cast<int>(st), static_cast<int>(i)});
    }
  }
  if (seqs.empty()) return 1.0;
  int64_t total = 0;
  for (auto [st, i] : seqs) total += data.stores()[static_cast<size_t>(st)]->sequences()[static_cast<size_t>(i)].frames;
  const int64_t every = std::max<int64_t>(1, total / std::max(1, max_frames));
  torch::NoGradGuard no_grad;
  disp->eval();
  int64_t k = 0;
  for (auto [st, i] : seqs) {
    const FrameStore& store = *data.stores()[static_cast<size_t>(st)];
    const StoredSequence& seq = store.sequences()[static_cast<size_t>(i)];
    const size_t pixels = static_cast<size_t>(seq.width * seq.height);
    std::vector<uint8_t> rgb(pixels * 3);
    for (int64_t t = 0; t < seq.frames; ++t, ++k) {
      if (k % every) continue;
      store.read_rgb(static_cast<size_t>(i), t, rgb.data());
      std::vector<float> depth(pixels);
      store.read_depth(static_cast<size_t>(i), t, depth.data());
      // At the frame's size, as DepthModel predicts (network_input.h).
      const torch::Tensor x = torch::from_blob(rgb.data(), {1, seq.height, seq.width, 3}, torch::kByte).permute({0, 3, 1, 2});
      const torch::Tensor d = (1.0 / frame_disparity(disp, x.to(device), s.height, s.width)).to(torch::kCPU).contiguous();
      pred.emplace_back(d.data_ptr<float>(), d.data_ptr<float>() + pixels);
      gt.push_back(std::move(depth));
    }
  }
  disp->train();
  return calibrate_metric_scale(gt, pred, data.stores().front()->far_m());
}

// depth/pretrain.pt -> depth/tensorboard/pretrain/ (TensorBoard shows each folder as a run).
std::string tensorboard_dir(const std::string& out) {
  const fs::path p(out);
  return (p.parent_path() / "tensorboard" / p.stem()).string();
}

struct SampleFrame {
  int width = 0, height = 0;
  double far_m = 100;
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
};

// The same frames at every checkpoint: evenly over the first sequence with ground truth.
std::vector<SampleFrame> sample_frames(const SnippetDataset& data, int count) {
  for (const auto& store : data.stores()) {
    for (size_t i = 0; i < store->sequences().size(); ++i) {
      const StoredSequence& seq = store->sequences()[i];
      if (!seq.has_depth || seq.frames < 1) continue;
      std::vector<SampleFrame> out;
      for (int k = 0; k < count; ++k) {
        SampleFrame f;
        f.width = static_cast<int>(seq.width);
        f.height = static_cast<int>(seq.height);
        f.far_m = store->far_m();
        f.rgb.resize(static_cast<size_t>(f.width * f.height * 3));
        f.depth.resize(static_cast<size_t>(f.width * f.height));
        const int64_t t = seq.frames * k / count;
        store->read_rgb(i, t, f.rgb.data());
        store->read_depth(i, t, f.depth.data());
        out.push_back(std::move(f));
      }
      return out;
    }
  }
  return {};
}

// Rows RGB | ground truth | prediction, the prediction median-scaled to the ground truth (training has no
// metric scale yet). Evaluation mode for the forward pass only: no statistics change, no random numbers drawn.
void log_sample_image(EventWriter& events, int64_t step, const std::vector<SampleFrame>& samples, DispResNet& disp,
                      const TrainSettings& s, const torch::Device& device) {
  std::vector<cv::Mat> rows;
  {
    torch::NoGradGuard no_grad;
    disp->eval();
    for (const SampleFrame& f : samples) {
      const torch::Tensor x =
          torch::from_blob(const_cast<uint8_t*>(f.rgb.data()), {1, f.height, f.width, 3}, torch::kByte).permute({0, 3, 1, 2});
      const torch::Tensor d = (1.0 / frame_disparity(disp, x.to(device), s.height, s.width)).to(torch::kCPU).contiguous();
      std::vector<float> pred(d.data_ptr<float>(), d.data_ptr<float>() + f.depth.size());
      const double ratio = calibrate_metric_scale({f.depth}, {pred}, f.far_m);
      for (float& v : pred) v = static_cast<float>(v * ratio);
      if (!rows.empty() && rows.front().size() != cv::Size(3 * f.width, f.height)) continue;
      rows.push_back(depth_sample_row(f.rgb.data(), f.depth.data(), pred.data(), f.width, f.height));
    }
    disp->train();
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  std::vector<uint8_t> png;
  cv::imencode(".png", sheet, png);
  events.image(step, "samples/rgb_groundtruth_prediction", png, sheet.rows, sheet.cols, 3);
  events.flush();
}

// The checkpoint is a set (networks, Adam, iteration), replaced as one (core/atomic_file.h).
void save_checkpoint(const fs::path& dir, Networks& nets, torch::optim::Adam& adam, int64_t iteration) {
  write_directory(dir.string(), [&](const std::string& partial_dir) {
    const fs::path partial(partial_dir);
    save_torch_file(nets.disp, (partial / "disp.pt").string());
    save_torch_file(nets.pose, (partial / "pose.pt").string());
    save_adam(adam, (partial / "adam.pt").string());
    write_file_atomically((partial / "state.json").string(), nlohmann::json{{"iteration", iteration}}.dump());
  });
}

// A finished run asked to resume: its summary from the model file, and what a kill after the model's
// rename left to tidy (the checkpoint, the registry row).
TrainSummary finished_run(const TrainSettings& s, const TrainRequest& req, const fs::path& ckpt) {
  TrainSummary summary;
  summary.out = req.out;
  const DepthModelMeta meta = read_depth_model_meta(req.out);
  summary.iterations = meta.iterations;
  summary.scale = meta.scale;
  summary.already_complete = true;
  fs::remove_all(ckpt);
  Registry registry(req.registry_path);
  registry.settle_completed_run("depth_" + s.stage, req.out, "depth_model", req.out, [&](int64_t run_id) {
    registry.set_metric(run_id, meta.iterations, "metric_scale", meta.scale);
  });
  return summary;
}

// The iteration a checkpoint continues from (0 without one), its networks and Adam state loaded.
int64_t load_checkpoint(const fs::path& ckpt, Networks& nets, torch::optim::Adam& adam, const torch::Device& device) {
  if (!fs::exists(ckpt / "state.json")) return 0;
  std::ifstream in(ckpt / "state.json");
  const int64_t start = nlohmann::json::parse(in).at("iteration").get<int64_t>();
  torch::load(nets.disp, (ckpt / "disp.pt").string(), device);
  torch::load(nets.pose, (ckpt / "pose.pt").string(), device);
  load_adam(adam, (ckpt / "adam.pt").string(), device);
  return start;
}

LossWeights loss_weights(const TrainSettings& s) {
  LossWeights w;
  w.photometric = s.photometric_weight;
  w.smoothness = s.smoothness_weight;
  w.geometry = s.geometry_weight;
  w.best_reference = s.best_reference;
  w.supervision = s.supervision_weight;
  w.warmup_trains_pose = s.warmup_trains_pose_net;
  w.pose_regression_alone = s.pose_regression_alone;
  if (w.supervision > 0) spdlog::info("ground-truth depth supervision, weight {} (not in the paper's objective)", w.supervision);
  if (s.pose_warmup > 0) {
    spdlog::info("pose warm start: the first {} iterations warp with the true poses{} (not in the paper's objective; "
                 "no depth labels)", s.pose_warmup,
                 s.warmup_trains_pose_net ? " and regress PoseNet on them" : "; PoseNet is not run (depth.warmup_trains_pose_net)");
  }
  if (s.pose_regression > s.pose_warmup) {
    spdlog::info("pose regression: PoseNet's own poses drive the warp from iteration {}, and PoseNet is regressed on the "
                 "true poses until iteration {}{} (not in the paper's objective; no depth labels)",
                 s.pose_warmup, s.pose_regression,
                 s.pose_regression_alone ? ", from that alone (depth.pose_regression_alone)" : "");
  }
  return w;
}

// <out>.metrics.csv (rows after a resumed run's checkpoint dropped), the same values in TensorBoard, and
// the loss terms as registry metrics.
class TrainingMetrics {
 public:
  TrainingMetrics(const TrainRequest& req, int64_t start, Registry& registry, int64_t run_id)
      : csv_path_(req.out + ".metrics.csv"), registry_(registry), run_id_(run_id) {
    std::string header = "iteration";
    for (const char* c : kColumns) header += std::string(",") + c;
    keep_csv_rows_through(csv_path_.string(), header, start);
    csv_.open(csv_path_, std::ios::app);
    if (!csv_) throw RunError(csv_path_.string() + ": cannot write (read-only folder?)");
    events_ = std::make_unique<EventWriter>(tensorboard_dir(req.out), start);
  }
  EventWriter& events() { return *events_; }
  // A run that fails with neither a model nor a checkpoint to resume from leaves no metrics CSV either.
  void remove_unless_resumable(const TrainRequest& req, const fs::path& ckpt) {
    std::error_code ec;
    if (fs::exists(req.out, ec) || fs::exists(ckpt / "state.json", ec)) return;
    csv_.close();
    fs::remove(csv_path_, ec);
  }
  void log(int64_t iteration, const SnippetLoss& loss, double rate, const LossWeights& weights) {
    const double total = loss.total.item<double>();
    const double values[] = {total, loss.photometric.item<double>(), loss.smoothness.item<double>(), loss.geometry.item<double>(),
                             rate, loss.supervision.item<double>(), loss.pose.item<double>()};
    csv_ << iteration;
    for (size_t c = 0; c < std::size(kColumns); ++c) {
      csv_ << "," << values[c];
      events_->scalar(iteration, std::string("metrics/") + kColumns[c], values[c]);
    }
    csv_ << "\n";
    csv_.flush();
    events_->flush();
    registry_.add_metric(run_id_, iteration, "loss_total", total);
    registry_.add_metric(run_id_, iteration, "loss_photometric", values[1]);
    registry_.add_metric(run_id_, iteration, "loss_smoothness", values[2]);
    registry_.add_metric(run_id_, iteration, "loss_geometry", values[3]);
    registry_.add_metric(run_id_, iteration, "iterations_per_s", rate);
    if (weights.supervision > 0) registry_.add_metric(run_id_, iteration, "loss_supervision", values[5]);
    if (weights.pose_supervision > 0 && (weights.warmup_trains_pose || !weights.true_pose_warp)) registry_.add_metric(run_id_, iteration, "loss_pose", values[6]);
  }

 private:
  static constexpr const char* kColumns[] = {"total", "photometric", "smoothness", "geometry", "iterations_per_s",
                                             "supervision", "pose"};
  fs::path csv_path_;
  Registry& registry_;
  int64_t run_id_;
  std::ofstream csv_;
  std::unique_ptr<EventWriter> events_;
};

// What PoseNet's gradient comes from at iteration `it`: the regression on the true poses (bit 1) and the
// warp's terms (bit 2); 0 while PoseNet is not run.
int pose_gradient_sources(const TrainSettings& s, int64_t it) {
  const bool warm = it < s.pose_warmup;
  const bool regressed = it < s.pose_regression && (!warm || s.warmup_trains_pose_net);
  const bool warped = !warm && !(s.pose_regression_alone && it < s.pose_regression);
  return (regressed ? 1 : 0) | (warped ? 2 : 0);
}

const char* pose_gradient_sources_name(int sources) {
  switch (sources) {
    case 3: return "the regression and the warp";
    case 2: return "the warp";
    case 1: return "the regression";
    default: return "nothing (PoseNet not run)";
  }
}

// One iteration: a batch drawn from (seed, iteration), the snippet objective, one Adam step.
SnippetLoss train_step(const SnippetDataset& data, Networks& nets, torch::optim::Adam& adam, LossWeights& weights,
                       const TrainSettings& s, const TrainRequest& req, const torch::Device& device, int64_t it) {
  Rng rng(derive_seed(req.seed, "depth.batch", static_cast<uint64_t>(it)));
  std::vector<SnippetRef> refs;
  for (int b = 0; b < s.batch_size; ++b) refs.push_back(data.train()[rng.uniform_int(data.train().size())]);
  weights.pose_supervision = it < s.pose_regression ? 1.0 : 0.0;
  weights.true_pose_warp = it < s.pose_warmup;
  const SnippetBatch batch = data.load(refs, s.augment, rng, weights.supervision > 0, weights.pose_supervision > 0,
                                       s.pose_warmup_translation_scale);
  const torch::Tensor tgt = normalize_images(batch.target.to(device));
  std::vector<torch::Tensor> ref_images;
  for (const auto& r : batch.references) ref_images.push_back(normalize_images(r.to(device)));
  auto on_device = [&](const torch::Tensor& t) { return t.defined() ? t.to(device) : torch::Tensor(); };
  const SnippetLoss loss = snippet_objective(nets.disp, nets.pose, tgt, ref_images, batch.K.to(device), weights,
                                             on_device(batch.target_depth), data.stores().front()->far_m(),
                                             on_device(batch.ref_from_target), on_device(batch.target_from_ref),
                                             NetworkPasses{s.precision, s.joint_passes});
  if (!std::isfinite(loss.total.item<double>())) {
    throw RunError("non-finite loss at iteration " + std::to_string(it) + "; the last good checkpoint is in " + req.out +
                   ".ckpt (rerun with --resume, perhaps with a lower learning rate)");
  }
  adam.zero_grad();
  loss.total.backward();
  adam.step();
  return loss;
}

// A model file after `iterations`: networks on the CPU, the metric scale (calibrated on ground truth for
// gt_median). The networks go back to the device afterwards (a snapshot is taken mid-run).
double save_model(const std::string& path, int64_t iterations, const SnippetDataset& data, Networks& nets,
                  const TrainSettings& s, const std::string& config_json, const torch::Device& device) {
  DepthModelMeta meta;
  meta.layers = s.layers;
  meta.width = s.width;
  meta.height = s.height;
  meta.iterations = iterations;
  meta.stage = s.stage;
  meta.config_json = config_json;
  meta.scale_kind = s.scale;
  meta.scale = s.scale == "fixed" ? s.fixed_scale : 1.0;
  if (s.scale == "gt_median") meta.scale = calibrate(data, nets.disp, s.calibration_frames, s, device);
  nets.disp->to(torch::kCPU);  // the model file holds CPU tensors whatever the training device
  nets.pose->to(torch::kCPU);
  save_depth_model(path, nets.disp, nets.pose, meta);
  nets.disp->to(device);
  nets.pose->to(device);
  return meta.scale;
}

std::string snapshot_path(const std::string& out, int64_t iteration) {
  char name[32];
  std::snprintf(name, sizeof name, "it_%06lld.pt", static_cast<long long>(iteration));
  return (fs::path(out + ".snapshots") / name).string();
}

}  // namespace

TrainSummary run_training(const TrainSettings& s, const TrainRequest& req, const std::string& config_json) {
  if (req.data.empty()) throw InputError("--data: at least one sequences file or KITTI folder");
  if (req.out.empty()) throw InputError("--out is required");
  const fs::path ckpt = req.out + ".ckpt";
  recover_directory(ckpt.string());
  if (fs::exists(req.out) && !req.resume) throw InputError(req.out + ": already exists; pass --resume to keep it, or remove it");
  if (fs::exists(ckpt) && !req.resume) {
    throw InputError(ckpt.string() + ": an interrupted run left a checkpoint here; pass --resume to continue, or remove it");
  }
  if (fs::exists(req.out)) return finished_run(s, req, ckpt);  // --resume of a finished run
  at::set_num_threads(thread_budget());
  torch::manual_seed(req.seed);
  const SnippetDataset data(req.data, s.stride, s.width, s.height, s.val_fraction, req.seed, s.selection);
  spdlog::info("{} training snippets, {} validation snippets from {} source(s); selection dropped {} static "
               "(< {} m) and {} turning (> {} rad){}",
               data.train().size(), data.val().size(), data.stores().size(), data.dropped_static(),
               s.selection.min_translation_m, data.dropped_rotation(), s.selection.max_rotation_rad,
               data.unselected() ? fmt::format("; {} snippets without poses kept unselected", data.unselected()) : "");
  Networks nets{DispResNet(s.layers, s.scales), PoseResNet()};
  if (!req.init.empty()) load_depth_model(req.init, nets.disp, &nets.pose);
  const torch::Device device = torch_device(req.device);
  nets.disp->to(device);
  nets.pose->to(device);
  const torch::optim::AdamOptions adam_options = torch::optim::AdamOptions(s.learning_rate).betas({0.9, 0.999});
  std::vector<torch::optim::OptimizerParamGroup> groups;
  if (s.pose_learning_rate_factor == 1.0 && s.pose_head_learning_rate_factor == 1.0) {
    // one group, the reference's (and the checkpoints' layout before the factors)
    std::vector<torch::Tensor> params = nets.disp->parameters();
    for (const auto& p : nets.pose->parameters()) params.push_back(p);
    groups.emplace_back(params);
  } else {
    auto options_at = [&](double factor) {
      auto o = std::make_unique<torch::optim::AdamOptions>(adam_options);
      o->lr(s.learning_rate * factor);
      return o;
    };
    groups.emplace_back(nets.disp->parameters());
    if (s.pose_head_learning_rate_factor == 1.0) {
      groups.emplace_back(nets.pose->parameters(), options_at(s.pose_learning_rate_factor));
    } else {  // PoseNet's last layer in a group of its own
      const std::vector<torch::Tensor> head = nets.pose->decoder[3]->parameters();
      std::vector<torch::Tensor> body;
      for (const auto& p : nets.pose->parameters()) {
        if (std::none_of(head.begin(), head.end(), [&](const torch::Tensor& h) { return h.is_same(p); })) body.push_back(p);
      }
      groups.emplace_back(body, options_at(s.pose_learning_rate_factor));
      groups.emplace_back(head, options_at(s.pose_learning_rate_factor * s.pose_head_learning_rate_factor));
    }
  }
  torch::optim::Adam adam(groups, adam_options);
  const int64_t start = req.resume ? load_checkpoint(ckpt, nets, adam, device) : 0;
  if (start > 0) spdlog::info("resuming {} at iteration {}", req.out, start);

  Registry registry(req.registry_path);
  const int64_t run_id = registry.start_run("depth_" + s.stage, req.out, config_json, req.resume, TORCH_VERSION, "");
  for (const std::string& d : req.data) {
    if (fs::is_regular_file(d)) registry.add_input(run_id, registry.run_of_artifact(d), d, sha256_file(d));
  }
  // What a killed run recorded after its checkpoint is recorded again from there (no duplicated metrics).
  if (req.resume) registry.remove_metrics_after(run_id, start);
  registry.set_metric(run_id, 0, "snippets_train", static_cast<double>(data.train().size()));
  registry.set_metric(run_id, 0, "snippets_dropped_static", static_cast<double>(data.dropped_static()));
  registry.set_metric(run_id, 0, "snippets_dropped_rotation", static_cast<double>(data.dropped_rotation()));
  std::unique_ptr<TrainingMetrics> metrics;
  registry.guard_run(run_id, [&] { metrics = std::make_unique<TrainingMetrics>(req, start, registry, run_id); });
  const std::vector<SampleFrame> samples = sample_frames(data, 2);
  LossWeights weights = loss_weights(s);
  nets.disp->train();
  nets.pose->train();
  Progress progress("depth_train " + s.stage, static_cast<uint64_t>(s.iterations), "it", static_cast<uint64_t>(start));
  const auto t0 = std::chrono::steady_clock::now();
  TrainSummary summary;
  summary.out = req.out;
  struct RemoveOrphanCsv {
    TrainingMetrics& metrics;
    const TrainRequest& req;
    const fs::path& ckpt;
    ~RemoveOrphanCsv() { metrics.remove_unless_resumable(req, ckpt); }
  } remove_orphan_csv{*metrics, req, ckpt};
  registry.record_run(run_id, [&] {
    for (int64_t it = start; it < s.iterations; ++it) {
      const int pose_sources = pose_gradient_sources(s, it);
      if (s.pose_adam_reset && it > 0 && pose_sources != pose_gradient_sources(s, it - 1)) {
        clear_adam_state(adam, nets.pose->parameters());
        spdlog::info("iteration {}: PoseNet's Adam moments cleared, its gradient now from {} (depth.pose_adam_reset)", it,
                     pose_gradient_sources_name(pose_sources));
      }
      const SnippetLoss loss = train_step(data, nets, adam, weights, s, req, device, it);
      if (it == start) summary.first_loss = loss.total.item<double>();
      summary.last_loss = loss.total.item<double>();
      const int64_t done = it + 1;
      progress.advance(1);
      if (done % s.log_every == 0 || done == s.iterations) metrics->log(done, loss, progress.rate_per_s(), weights);
      if (done % s.checkpoint_every == 0 && !samples.empty()) {
        log_sample_image(metrics->events(), done, samples, nets.disp, s, device);
      }
      if (s.snapshot_every > 0 && done % s.snapshot_every == 0) {
        fs::create_directories(req.out + ".snapshots");
        save_model(snapshot_path(req.out, done), done, data, nets, s, config_json, device);
      }
      if (done % s.checkpoint_every == 0 || stop_requested()) save_checkpoint(ckpt, nets, adam, done);
      throw_if_stop_requested("depth training");
    }
    progress.finish();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary.iterations = s.iterations;
    summary.iterations_per_s = seconds > 0 ? static_cast<double>(s.iterations - start) / seconds : 0;
    summary.scale = save_model(req.out, s.iterations, data, nets, s, config_json, device);
    if (s.scale == "gt_median") spdlog::info("metric scale (median of ground truth / prediction): {:.4f}", summary.scale);
    registry.add_file_artifact(run_id, "depth_model", req.out);
    registry.set_metric(run_id, s.iterations, "metric_scale", summary.scale);
    fs::remove_all(ckpt);
  });
  return summary;
}

}  // namespace dcuprl
