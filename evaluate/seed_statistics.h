// Aggregates over training seeds as rliable computes them (Agarwal et al., NeurIPS 2021, "Deep RL at the
// edge of the statistical precipice"): the interquartile mean, stratified bootstrap intervals (percentile
// method), the probability of improvement, and IQM learning curves with their bands. Where statistics.h's
// Wilson intervals cover the evaluation episodes of one agent, these cover the spread between agents
// trained with different seeds.
//
// Scores are a runs x tasks matrix, scores[run][task] (here a run is a training seed and a task a world;
// most calls have one task). Every run holds a score for every task.
//
// Contract: pure functions; every bootstrap draws from the project's Rng (core/rng.h) seeded from
// BootstrapOptions::seed alone, so one input gives one interval on every machine. Invalid input (no runs,
// no tasks, rows of different lengths, a confidence outside (0, 1), no replicates) is
// std::invalid_argument.
#pragma once
#include <cstdint>
#include <map>
#include <vector>

#include "evaluate/statistics.h"

namespace dcuprl {

using RunScores = std::vector<std::vector<double>>;  // scores[run][task]

// scipy.stats.trim_mean(scores, 0.25), rliable's IQM: sorted, floor(n / 4) values cut from each end, the
// mean of the rest (n = 5: the middle 3; n = 4: the middle 2; n < 4: the mean of all). Empty: invalid_argument.
double interquartile_mean(std::vector<double> scores);

// rliable's aggregate_iqm: the IQM of all runs x tasks scores together.
double aggregate_iqm(const RunScores& scores);
// rliable's aggregate_mean: the mean over runs of each task, averaged over tasks.
double aggregate_mean(const RunScores& scores);

enum class Aggregate { iqm, mean };
double aggregate(const RunScores& scores, Aggregate aggregate);

// rliable's get_interval_estimates defaults: 50,000 replicates, 95%, the percentile method.
constexpr int64_t kBootstrapReplicates = 50000;
constexpr double kBootstrapConfidence = 0.95;

struct BootstrapOptions {
  uint64_t seed = 0;
  int64_t replicates = kBootstrapReplicates;
  double confidence = kBootstrapConfidence;
};

// A point estimate (the aggregate of the scores themselves) and its bootstrap interval.
struct IntervalEstimate {
  double estimate = 0;
  Interval ci;
};

// The q-quantile, q in [0, 1], with linear interpolation between order statistics: numpy.percentile's
// default (method "linear", R's type 7), which arch's percentile intervals use. Empty: invalid_argument.
double linear_quantile(std::vector<double> values, double q);

// The percentile interval of bootstrap replicates: the (1 - c) / 2 and (1 + c) / 2 linear quantiles.
Interval percentile_interval(std::vector<double> replicates, double confidence);

// The aggregate of each stratified bootstrap replicate (rliable's StratifiedBootstrap): every replicate
// resamples the runs with replacement independently within each task. Draws: replicate by replicate, task
// by task, run by run, uniform_int(runs) from Rng(derive_seed(seed, "stratified_bootstrap")).
std::vector<double> stratified_bootstrap_replicates(const RunScores& scores, Aggregate aggregate, uint64_t seed,
                                                    int64_t replicates);

// The aggregate of the scores and its stratified bootstrap percentile interval (get_interval_estimates).
IntervalEstimate stratified_bootstrap_interval(const RunScores& scores, Aggregate aggregate,
                                               const BootstrapOptions& options = {});

// rliable's probability_of_improvement: per task the Mann-Whitney statistic over all pairs of runs,
// P(x > y) + P(x = y) / 2, averaged over tasks. x and y have the same tasks; their run counts may differ.
double probability_of_improvement(const RunScores& x, const RunScores& y);

// The probability of improvement and its interval by a stratified independent bootstrap (rliable's
// StratifiedIndependentBootstrap): each replicate resamples x's runs, then y's, within each task, from
// Rng(derive_seed(seed, "stratified_independent_bootstrap")).
IntervalEstimate probability_of_improvement_interval(const RunScores& x, const RunScores& y,
                                                     const BootstrapOptions& options = {});

// One seed's learning curve: step -> score.
using SeedCurve = std::map<int64_t, double>;

// The IQM across seeds at each step with its bootstrap interval (rliable's sample-efficiency curves).
struct CurveBand {
  std::vector<int64_t> steps;
  std::vector<IntervalEstimate> iqm;  // one a step
};

// Only the steps every curve has (a seed whose run stopped early shortens the band); at each, the seeds'
// scores as runs x 1 task, and its stratified_bootstrap_interval of the IQM, with the same options (and so
// the same resampled runs) at every step. No curves: an empty band.
CurveBand iqm_learning_curve(const std::vector<SeedCurve>& curves, const BootstrapOptions& options = {});

}  // namespace dcuprl
