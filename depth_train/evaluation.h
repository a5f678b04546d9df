// depth_train eval and predict as library calls. eval: the literature's metrics, median-scaled and with the
// model's stored metric scale, over all valid pixels and over ground truth <= 5 m (the agent's range),
// beside a constant-depth baseline so the numbers can be read, plus the mean absolute error of the agent's
// uint8 100 x 100 observation and the within-frame spread of log depth (is the prediction near-constant?);
// results go to the registry and a table: a depth_eval row started once the model and data load, marked
// finished, failed or interrupted by how the evaluation ended, with the model and data as inputs, the
// depth_metrics rows and the sample sheet as its artifact, and PoseNet's ATE and rotation error
// (pose_evaluation.h) as its pose_* metrics. predict: metric depth
// for every frame as a depth_predictions v1 HDF5 file.
#pragma once
#include <string>
#include <vector>

#include "depth_train/depth_metrics.h"
#include "depth_train/depth_model.h"
#include "depth_train/eval_table.h"
#include "depth_train/pose_evaluation.h"
#include "depth_train/precision.h"

namespace dcuprl {

struct EvalRequest {
  std::string model, data, registry_path = "runs/registry.sqlite", device = "cpu", samples_png;
  int every = 1;  // evaluate every n-th frame
  int pose_stride = 0;  // PoseNet's accuracy over snippets of frames this far apart (depth.stride); 0: not measured
  Precision precision = Precision::fp32;  // of the network's forward pass (resolved)
  DepthGraph graph = DepthGraph::eager;   // depth.inference_graph
};

struct EvalSummary {
  std::vector<EvalRow> rows;
  double observation_mae = 0;  // uint8 units of the 100 x 100 observation, metric scale
  // Mean over frames of the within-frame spread of log depth (all valid pixels): prediction vs ground truth.
  double log_spread_prediction = 0, log_spread_ground_truth = 0;
  int64_t frames = 0;
  PoseAccuracy pose;  // snippets 0: not measured (or no stored poses)
};

EvalSummary run_eval(const EvalRequest& request);
std::string format_eval_table(const EvalSummary& summary);  // read back by parse_eval_table (eval_table.h)

struct PredictRequest {
  std::string model, data, out, registry_path = "runs/registry.sqlite", device = "cpu";
  Precision precision = Precision::fp32;
  DepthGraph graph = DepthGraph::eager;
};
void run_predict(const PredictRequest& request);

}  // namespace dcuprl
