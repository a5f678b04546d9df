// The statistics over training seeds against cases worked by hand: the IQM's cut, the probability of
// improvement's pair counts, bootstrap replicate distributions that can be enumerated, stratification,
// and reproducibility from the seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/rng.h"
#include "evaluate/seed_statistics.h"

using namespace dcuprl;

namespace {

// One task: runs x 1.
RunScores one_task(const std::vector<double>& scores) {
  RunScores m;
  for (double s : scores) m.push_back({s});
  return m;
}

double fraction_equal(const std::vector<double>& values, double v) {
  return static_cast<double>(std::count(values.begin(), values.end(), v)) / static_cast<double>(values.size());
}

// Five binomial standard deviations of a fraction p estimated from n draws.
double binomial_tolerance(double p, int64_t n) { return 5 * std::sqrt(p * (1 - p) / static_cast<double>(n)); }

}  // namespace

TEST(InterquartileMean, CutsAQuarterFromEachEndRoundedDown) {
  EXPECT_DOUBLE_EQ(interquartile_mean({1, 2, 3, 4, 100}), 3.0);  // n = 5: cut 1 each end, mean of 2, 3, 4
  // n = 8: sorted -50 1 3 5 6 7 10 100, cut 2 each end: (3 + 5 + 6 + 7) / 4.
  EXPECT_DOUBLE_EQ(interquartile_mean({10, 1, 7, 3, 100, 5, -50, 6}), 5.25);
  EXPECT_DOUBLE_EQ(interquartile_mean({1, 2, 3, 10}), 2.5);  // n = 4: the middle 2
  EXPECT_DOUBLE_EQ(interquartile_mean({1, 2, 6}), 3.0);      // n = 3: nothing cut, the mean
  EXPECT_DOUBLE_EQ(interquartile_mean({1, 9}), 5.0);
  EXPECT_DOUBLE_EQ(interquartile_mean({7}), 7.0);
  // n = 7: cut 1 each end (floor 1.75): sorted 0 1 2 3 4 5 60 -> (1 + 2 + 3 + 4 + 5) / 5.
  EXPECT_DOUBLE_EQ(interquartile_mean({60, 0, 5, 1, 4, 2, 3}), 3.0);
  EXPECT_THROW(interquartile_mean({}), std::invalid_argument);
}

TEST(InterquartileMean, DoesNotDependOnOrder) {
  std::vector<double> v{4, -1, 9, 2.5, 7};
  std::sort(v.begin(), v.end());
  const double first = interquartile_mean(v);
  EXPECT_DOUBLE_EQ(first, (2.5 + 4 + 7) / 3);
  int orders = 0;
  do {
    EXPECT_EQ(interquartile_mean(v), first);
    ++orders;
  } while (std::next_permutation(v.begin(), v.end()));
  EXPECT_EQ(orders, 120);
}

TEST(Aggregates, IqmPoolsRunsAndTasksMeanAveragesTaskMeans) {
  const RunScores m{{1, 100}, {2, 3}, {4, 5}};
  // Pooled: 1 2 3 4 5 100, cut 1 each end.
  EXPECT_DOUBLE_EQ(aggregate_iqm(m), 3.5);
  EXPECT_DOUBLE_EQ(aggregate_mean(m), (7.0 / 3 + 36.0) / 2);
  EXPECT_THROW(aggregate_iqm({{1, 2}, {3}}), std::invalid_argument);
  EXPECT_THROW(aggregate_mean({}), std::invalid_argument);
  EXPECT_THROW(aggregate_mean({{}}), std::invalid_argument);
}

TEST(LinearQuantile, InterpolatesAsNumpysDefault) {
  // numpy.percentile([1, 2, 3, 4], [0, 25, 50, 90, 100]) = 1, 1.75, 2.5, 3.7, 4.
  const std::vector<double> v{4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(linear_quantile(v, 0), 1.0);
  EXPECT_DOUBLE_EQ(linear_quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(linear_quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(linear_quantile(v, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(linear_quantile(v, 1), 4.0);
  const Interval i = percentile_interval({0, 10, 20, 30, 40}, 0.5);  // the 25th and 75th percentiles
  EXPECT_DOUBLE_EQ(i.lo, 10.0);
  EXPECT_DOUBLE_EQ(i.hi, 30.0);
  EXPECT_THROW(linear_quantile({}, 0.5), std::invalid_argument);
  EXPECT_THROW(percentile_interval({1, 2}, 1.0), std::invalid_argument);
}

TEST(ProbabilityOfImprovement, CountsEveryPairTiesAsHalf) {
  // x = 1 beats 0 (1); x = 2 ties 2 twice, beats 0 (2); x = 3 beats all three (3): 6 of 9 pairs.
  EXPECT_DOUBLE_EQ(probability_of_improvement(one_task({1, 2, 3}), one_task({2, 2, 0})), 6.0 / 9);
  EXPECT_DOUBLE_EQ(probability_of_improvement(one_task({2, 2, 0}), one_task({1, 2, 3})), 3.0 / 9);
  // Different run counts: x = 1: 1, x = 2: 1.5, x = 3: 2, of 6 pairs.
  EXPECT_DOUBLE_EQ(probability_of_improvement(one_task({1, 2, 3}), one_task({2, 0})), 4.5 / 6);
  EXPECT_DOUBLE_EQ(probability_of_improvement(one_task({1, 5, 5, 9}), one_task({9, 5, 1, 5})), 0.5);
  EXPECT_DOUBLE_EQ(probability_of_improvement(one_task({5, 6}), one_task({1, 2, 3})), 1.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement(one_task({1, 2, 3}), one_task({5, 6})), 0.0);
}

TEST(ProbabilityOfImprovement, AveragesOverTasks) {
  // Task 0 as above (6/9); task 1: x all 0, y all 1 (0).
  const RunScores x{{1, 0}, {2, 0}, {3, 0}}, y{{2, 1}, {2, 1}, {0, 1}};
  EXPECT_DOUBLE_EQ(probability_of_improvement(x, y), (6.0 / 9 + 0) / 2);
  EXPECT_THROW(probability_of_improvement(x, one_task({1, 2})), std::invalid_argument);
}

TEST(StratifiedBootstrap, EqualScoresGiveAZeroWidthInterval) {
  for (Aggregate a : {Aggregate::iqm, Aggregate::mean}) {
    const IntervalEstimate e = stratified_bootstrap_interval(one_task({0.25, 0.25, 0.25, 0.25, 0.25}), a, {3, 2000});
    EXPECT_EQ(e.estimate, 0.25);
    EXPECT_EQ(e.ci.lo, 0.25);
    EXPECT_EQ(e.ci.hi, 0.25);
  }
}

// The mean of two resampled runs of {0, 1}: 0 (both draws 0, 1/4), 0.5 (1/2), 1 (1/4).
TEST(StratifiedBootstrap, ReplicatesOfTwoRunsFollowTheirEnumeratedDistribution) {
  const RunScores scores = one_task({0, 1});
  const std::vector<double> reps = stratified_bootstrap_replicates(scores, Aggregate::mean, 11, kBootstrapReplicates);
  ASSERT_EQ(reps.size(), static_cast<size_t>(kBootstrapReplicates));
  EXPECT_NEAR(fraction_equal(reps, 0.0), 0.25, binomial_tolerance(0.25, kBootstrapReplicates));
  EXPECT_NEAR(fraction_equal(reps, 0.5), 0.5, binomial_tolerance(0.5, kBootstrapReplicates));
  EXPECT_NEAR(fraction_equal(reps, 1.0), 0.25, binomial_tolerance(0.25, kBootstrapReplicates));
  EXPECT_EQ(fraction_equal(reps, 0.0) + fraction_equal(reps, 0.5) + fraction_equal(reps, 1.0), 1.0);
  // 2.5% and 97.5% lie within the quarter at each end; so do 10% and 90%; 30% and 70% within the middle half.
  for (double confidence : {0.95, 0.8}) {
    const IntervalEstimate e = stratified_bootstrap_interval(scores, Aggregate::mean, {11, kBootstrapReplicates, confidence});
    EXPECT_EQ(e.estimate, 0.5);
    EXPECT_EQ(e.ci.lo, 0.0) << confidence;
    EXPECT_EQ(e.ci.hi, 1.0) << confidence;
  }
  const IntervalEstimate middle = stratified_bootstrap_interval(scores, Aggregate::mean, {11, kBootstrapReplicates, 0.4});
  EXPECT_EQ(middle.ci.lo, 0.5);
  EXPECT_EQ(middle.ci.hi, 0.5);
}

// Two tasks, each constant over its runs: resampling within a task keeps one 0 and one 1 a run, so every
// replicate is 0.5. The same six scores as one stratum (6 runs x 1 task) vary.
TEST(StratifiedBootstrap, ResamplesWithinEachTask) {
  const RunScores two_tasks{{0, 1}, {0, 1}, {0, 1}};
  for (Aggregate a : {Aggregate::iqm, Aggregate::mean}) {
    const std::vector<double> reps = stratified_bootstrap_replicates(two_tasks, a, 5, 5000);
    EXPECT_EQ(fraction_equal(reps, 0.5), 1.0);
    const IntervalEstimate e = stratified_bootstrap_interval(two_tasks, a, {5, 5000});
    EXPECT_EQ(e.ci.lo, 0.5);
    EXPECT_EQ(e.ci.hi, 0.5);
    const IntervalEstimate pooled = stratified_bootstrap_interval(one_task({0, 1, 0, 1, 0, 1}), a, {5, 5000});
    EXPECT_EQ(pooled.estimate, 0.5);
    EXPECT_LT(pooled.ci.lo, 0.25);
    EXPECT_GT(pooled.ci.hi, 0.75);
  }
}

TEST(StratifiedBootstrap, TheSeedFixesTheInterval) {
  Rng rng(42);
  std::vector<double> scores;
  for (int i = 0; i < 10; ++i) scores.push_back(rng.normal());
  const RunScores m = one_task(scores);
  const IntervalEstimate a = stratified_bootstrap_interval(m, Aggregate::iqm, {1});
  const IntervalEstimate b = stratified_bootstrap_interval(m, Aggregate::iqm, {1});
  EXPECT_EQ(a.ci.lo, b.ci.lo);
  EXPECT_EQ(a.ci.hi, b.ci.hi);
  EXPECT_EQ(stratified_bootstrap_replicates(m, Aggregate::iqm, 1, 100), stratified_bootstrap_replicates(m, Aggregate::iqm, 1, 100));
  EXPECT_NE(stratified_bootstrap_replicates(m, Aggregate::iqm, 1, 100), stratified_bootstrap_replicates(m, Aggregate::iqm, 2, 100));
  // Another seed: the same interval within the percentiles' Monte Carlo error. The IQM of these 10 normals
  // has a bootstrap sd of about 0.27, so the 2.5% quantile of 50,000 replicates has a standard error of about
  // sqrt(0.025 * 0.975 / 50000) / (phi(1.96) / 0.27) = 0.005 (seeds 1 to 6 spread over 0.015); 0.04 is 8 of them.
  const IntervalEstimate c = stratified_bootstrap_interval(m, Aggregate::iqm, {2});
  EXPECT_EQ(c.estimate, a.estimate);
  EXPECT_NE(c.ci.lo, a.ci.lo);
  EXPECT_NEAR(c.ci.lo, a.ci.lo, 0.04);
  EXPECT_NEAR(c.ci.hi, a.ci.hi, 0.04);
  EXPECT_LT(a.ci.lo, a.estimate);
  EXPECT_GT(a.ci.hi, a.estimate);
}

TEST(StratifiedBootstrap, RejectsBadOptions) {
  EXPECT_THROW(stratified_bootstrap_interval(one_task({1, 2}), Aggregate::iqm, {1, 0}), std::invalid_argument);
  EXPECT_THROW(stratified_bootstrap_interval(one_task({1, 2}), Aggregate::iqm, {1, 10, 0.0}), std::invalid_argument);
  EXPECT_THROW(stratified_bootstrap_interval({{1, 2}, {3}}, Aggregate::iqm, {1, 10}), std::invalid_argument);
}

TEST(ProbabilityOfImprovementInterval, ResamplesBothSetsIndependently) {
  // Dominance survives every resample.
  const IntervalEstimate dominant = probability_of_improvement_interval(one_task({5, 6, 7}), one_task({1, 2}), {3, 5000});
  EXPECT_EQ(dominant.estimate, 1.0);
  EXPECT_EQ(dominant.ci.lo, 1.0);
  EXPECT_EQ(dominant.ci.hi, 1.0);
  // The hand example. Enumerating the 27 x 27 equally likely resamples: the replicate is 0 with probability
  // 0.011 and 1/6 with 0.033 (so the 2.5% quantile is 1/6); it is 1 with probability 0.073 (so the 97.5% is 1).
  const IntervalEstimate e = probability_of_improvement_interval(one_task({1, 2, 3}), one_task({2, 2, 0}), {3});
  EXPECT_DOUBLE_EQ(e.estimate, 6.0 / 9);
  EXPECT_DOUBLE_EQ(e.ci.lo, 1.0 / 6);
  EXPECT_DOUBLE_EQ(e.ci.hi, 1.0);
  const IntervalEstimate again = probability_of_improvement_interval(one_task({1, 2, 3}), one_task({2, 2, 0}), {3});
  EXPECT_EQ(again.ci.lo, e.ci.lo);
  EXPECT_EQ(again.ci.hi, e.ci.hi);
  // Equal sets: 0.5. Enumerated, the replicate is 0 with probability 0.021 and 1/18 with 0.012 (the 2.5%
  // quantile is 1/18), and symmetric about 0.5 (x and y swap roles).
  const IntervalEstimate equal = probability_of_improvement_interval(one_task({1, 2, 3}), one_task({1, 2, 3}), {3});
  EXPECT_EQ(equal.estimate, 0.5);
  EXPECT_DOUBLE_EQ(equal.ci.lo, 1.0 / 18);
  EXPECT_DOUBLE_EQ(equal.ci.hi, 17.0 / 18);
  // Two tasks with constant runs: task 0 x wins, task 1 y wins, every replicate 0.5.
  const IntervalEstimate tasks = probability_of_improvement_interval({{1, 0}, {1, 0}}, {{0, 1}, {0, 1}, {0, 1}}, {3, 2000});
  EXPECT_EQ(tasks.estimate, 0.5);
  EXPECT_EQ(tasks.ci.lo, 0.5);
  EXPECT_EQ(tasks.ci.hi, 0.5);
}

TEST(IqmLearningCurve, KeepsTheStepsEverySeedHas) {
  const std::vector<SeedCurve> curves{{{0, 0.1}, {10, 0.2}, {20, 0.5}, {30, 1.0}},
                                      {{0, 0.1}, {10, 0.4}, {30, 1.0}},
                                      {{0, 0.1}, {10, 0.9}, {20, 0.7}, {30, 1.0}, {40, 1.0}}};
  const CurveBand band = iqm_learning_curve(curves, {9});
  ASSERT_EQ(band.steps, (std::vector<int64_t>{0, 10, 30}));
  ASSERT_EQ(band.iqm.size(), 3u);
  EXPECT_DOUBLE_EQ(band.iqm[0].estimate, 0.1);
  EXPECT_DOUBLE_EQ(band.iqm[0].ci.lo, 0.1);
  EXPECT_DOUBLE_EQ(band.iqm[0].ci.hi, 0.1);
  EXPECT_DOUBLE_EQ(band.iqm[1].estimate, 0.5);  // three seeds: nothing cut, the mean of 0.2, 0.4, 0.9
  // Resampled means of three: all three draws the smallest (1/27 > 2.5%) or the largest.
  EXPECT_DOUBLE_EQ(band.iqm[1].ci.lo, 0.2);
  EXPECT_DOUBLE_EQ(band.iqm[1].ci.hi, 0.9);
  EXPECT_DOUBLE_EQ(band.iqm[2].estimate, 1.0);
  EXPECT_TRUE(iqm_learning_curve({}).steps.empty());
}
