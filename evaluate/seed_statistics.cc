#include "evaluate/seed_statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/rng.h"

namespace dcuprl {

namespace {

// A runs x tasks matrix stored task by task (each task's runs contiguous), the layout both aggregates and
// the per-task resampling read.
struct Columns {
  size_t runs = 0, tasks = 0;
  std::vector<double> values;  // values[task * runs + run]
  const double* task(size_t t) const { return values.data() + t * runs; }
};

Columns columns_of(const RunScores& scores, const char* what) {
  if (scores.empty()) throw std::invalid_argument(std::string(what) + ": no runs");
  Columns c;
  c.runs = scores.size();
  c.tasks = scores[0].size();
  if (c.tasks == 0) throw std::invalid_argument(std::string(what) + ": no tasks");
  c.values.resize(c.runs * c.tasks);
  for (size_t r = 0; r < c.runs; ++r) {
    if (scores[r].size() != c.tasks) {
      throw std::invalid_argument(std::string(what) + ": run " + std::to_string(r) + " has " + std::to_string(scores[r].size()) +
                                  " scores, run 0 has " + std::to_string(c.tasks));
    }
    for (size_t t = 0; t < c.tasks; ++t) c.values[t * c.runs + r] = scores[r][t];
  }
  return c;
}

void check_options(const BootstrapOptions& o) {
  if (o.replicates < 1) throw std::invalid_argument("bootstrap: replicates must be at least 1");
  if (!(o.confidence > 0 && o.confidence < 1)) throw std::invalid_argument("bootstrap: confidence must lie in (0, 1)");
}

// trim_mean(·, 0.25) of [begin, end), which it reorders.
double iqm_in_place(double* begin, double* end) {
  const size_t n = static_cast<size_t>(end - begin), cut = n / 4;  // int(0.25 n) as scipy cuts
  std::sort(begin, end);
  double sum = 0;
  for (double* p = begin + cut; p != end - cut; ++p) sum += *p;
  return sum / static_cast<double>(n - 2 * cut);
}

// The aggregate of a task-major matrix; `scratch` is the IQM's sorting space.
double aggregate_columns(const std::vector<double>& values, size_t runs, size_t tasks, Aggregate aggregate,
                         std::vector<double>& scratch) {
  if (aggregate == Aggregate::iqm) {
    scratch.assign(values.begin(), values.end());
    return iqm_in_place(scratch.data(), scratch.data() + scratch.size());
  }
  double total = 0;
  for (size_t t = 0; t < tasks; ++t) {
    double sum = 0;
    for (size_t r = 0; r < runs; ++r) sum += values[t * runs + r];
    total += sum / static_cast<double>(runs);
  }
  return total / static_cast<double>(tasks);
}

// Runs resampled with replacement within each task: out[task * runs + k] = in[task * runs + draw].
void resample_within_tasks(const Columns& in, Rng& rng, std::vector<double>& out) {
  out.resize(in.values.size());
  for (size_t t = 0; t < in.tasks; ++t) {
    const double* column = in.task(t);
    for (size_t k = 0; k < in.runs; ++k) out[t * in.runs + k] = column[rng.uniform_int(in.runs)];
  }
}

// The Mann-Whitney statistic of one task over all pairs, divided by the pair count.
double task_improvement(const double* x, size_t nx, const double* y, size_t ny) {
  double wins = 0;
  for (size_t i = 0; i < nx; ++i) {
    for (size_t j = 0; j < ny; ++j) wins += x[i] > y[j] ? 1.0 : x[i] == y[j] ? 0.5 : 0.0;
  }
  return wins / (static_cast<double>(nx) * static_cast<double>(ny));
}

double improvement_columns(const double* x, size_t nx, const double* y, size_t ny, size_t tasks) {
  double sum = 0;
  for (size_t t = 0; t < tasks; ++t) sum += task_improvement(x + t * nx, nx, y + t * ny, ny);
  return sum / static_cast<double>(tasks);
}

// numpy's "linear" quantile of sorted values: position (n - 1) q, interpolated between its two neighbours.
double quantile_of_sorted(const std::vector<double>& sorted, double q) {
  const double h = static_cast<double>(sorted.size() - 1) * q;
  const size_t below = static_cast<size_t>(std::floor(h));
  if (below + 1 >= sorted.size()) return sorted.back();
  const double lo = sorted[below], hi = sorted[below + 1];
  return lo + (h - static_cast<double>(below)) * (hi - lo);
}

}  // namespace

double interquartile_mean(std::vector<double> scores) {
  if (scores.empty()) throw std::invalid_argument("interquartile_mean: no scores");
  return iqm_in_place(scores.data(), scores.data() + scores.size());
}

double aggregate_iqm(const RunScores& scores) { return aggregate(scores, Aggregate::iqm); }

double aggregate_mean(const RunScores& scores) { return aggregate(scores, Aggregate::mean); }

double aggregate(const RunScores& scores, Aggregate aggregate) {
  const Columns c = columns_of(scores, "aggregate");
  std::vector<double> scratch;
  return aggregate_columns(c.values, c.runs, c.tasks, aggregate, scratch);
}

double linear_quantile(std::vector<double> values, double q) {
  if (values.empty()) throw std::invalid_argument("linear_quantile: no values");
  if (!(q >= 0 && q <= 1)) throw std::invalid_argument("linear_quantile: q must lie in [0, 1]");
  std::sort(values.begin(), values.end());
  return quantile_of_sorted(values, q);
}

Interval percentile_interval(std::vector<double> replicates, double confidence) {
  if (replicates.empty()) throw std::invalid_argument("percentile_interval: no replicates");
  if (!(confidence > 0 && confidence < 1)) throw std::invalid_argument("percentile_interval: confidence must lie in (0, 1)");
  std::sort(replicates.begin(), replicates.end());
  const double tail = (1 - confidence) / 2;
  return {quantile_of_sorted(replicates, tail), quantile_of_sorted(replicates, 1 - tail)};
}

std::vector<double> stratified_bootstrap_replicates(const RunScores& scores, Aggregate aggregate, uint64_t seed,
                                                    int64_t replicates) {
  check_options({seed, replicates, kBootstrapConfidence});
  const Columns c = columns_of(scores, "stratified_bootstrap");
  Rng rng(derive_seed(seed, "stratified_bootstrap"));
  std::vector<double> out, resampled, scratch;
  out.reserve(static_cast<size_t>(replicates));
  for (int64_t b = 0; b < replicates; ++b) {
    resample_within_tasks(c, rng, resampled);
    out.push_back(aggregate_columns(resampled, c.runs, c.tasks, aggregate, scratch));
  }
  return out;
}

IntervalEstimate stratified_bootstrap_interval(const RunScores& scores, Aggregate aggregate, const BootstrapOptions& o) {
  check_options(o);
  IntervalEstimate e;
  e.estimate = dcuprl::aggregate(scores, aggregate);
  e.ci = percentile_interval(stratified_bootstrap_replicates(scores, aggregate, o.seed, o.replicates), o.confidence);
  return e;
}

double probability_of_improvement(const RunScores& x, const RunScores& y) {
  const Columns cx = columns_of(x, "probability_of_improvement (x)"), cy = columns_of(y, "probability_of_improvement (y)");
  if (cx.tasks != cy.tasks) {
    throw std::invalid_argument("probability_of_improvement: x has " + std::to_string(cx.tasks) + " tasks, y " + std::to_string(cy.tasks));
  }
  return improvement_columns(cx.values.data(), cx.runs, cy.values.data(), cy.runs, cx.tasks);
}

IntervalEstimate probability_of_improvement_interval(const RunScores& x, const RunScores& y, const BootstrapOptions& o) {
  check_options(o);
  IntervalEstimate e;
  e.estimate = probability_of_improvement(x, y);  // checks the shapes
  const Columns cx = columns_of(x, "x"), cy = columns_of(y, "y");
  Rng rng(derive_seed(o.seed, "stratified_independent_bootstrap"));
  std::vector<double> replicates, rx, ry;
  replicates.reserve(static_cast<size_t>(o.replicates));
  for (int64_t b = 0; b < o.replicates; ++b) {
    resample_within_tasks(cx, rng, rx);
    resample_within_tasks(cy, rng, ry);
    replicates.push_back(improvement_columns(rx.data(), cx.runs, ry.data(), cy.runs, cx.tasks));
  }
  e.ci = percentile_interval(std::move(replicates), o.confidence);
  return e;
}

CurveBand iqm_learning_curve(const std::vector<SeedCurve>& curves, const BootstrapOptions& o) {
  CurveBand band;
  if (curves.empty()) return band;
  for (const auto& [step, value] : curves[0]) {
    RunScores scores{{value}};
    for (size_t s = 1; s < curves.size(); ++s) {
      const auto it = curves[s].find(step);
      if (it == curves[s].end()) break;
      scores.push_back({it->second});
    }
    if (scores.size() != curves.size()) continue;  // a step some seed lacks
    band.steps.push_back(step);
    band.iqm.push_back(stratified_bootstrap_interval(scores, Aggregate::iqm, o));
  }
  return band;
}

}  // namespace dcuprl
