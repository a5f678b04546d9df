// The report's statistics over training seeds, as rliable computes them (seed_statistics.h): each world's
// evaluations of trained agents grouped by label and input (the workflow's <agent>_seed<N> folders of one
// method and input fall into one group), one evaluation a training seed; per group of 2 or more seeds the
// IQM of success, moving success, mean speed and mean path with 95% stratified bootstrap intervals, and
// the probability that depth_cuprl improves on it (moving success); per training label of 2 or more seeds
// the IQM band of the periodic evaluation's success fraction; and results.json.
//
// Contract: pure functions of the gathered evaluations and curves. Every interval is drawn from the fixed
// kReportBootstrapSeed, so one registry gives one report on every machine. Baselines (no training) are
// left out; an agent evaluation without a known training seed, or an older evaluation of a seed already
// in its group, is left out with a note.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "evaluate/report_model.h"

namespace dcuprl {

// Every interval of the report, tables and bands alike, with rliable's 50,000 replicates (kBootstrapReplicates;
// a band of a hundred steps over 3 seeds takes about 0.3 s).
constexpr uint64_t kReportBootstrapSeed = 2021;
constexpr char kImprovementReference[] = "depth_cuprl";  // the label whose improvement on the others is shown

std::vector<WorldSeeds> gather_seed_statistics(const std::vector<ReportEvaluation>& evaluations,
                                               const std::vector<WorldCurves>& curves);

// The paper's Table I (REFERENCE.md): success over 1,000 test episodes per method on its env 1 and env 2,
// which the shipped stage1 and stage2 stand for; shown beside the over-seeds tables, labelled as the paper's.
ReportTable paper_table_one();

// results.json: the revision, runs folder and time of the report; the bootstrap's definition; per world
// every group's per-seed values and (2 or more seeds) its aggregates, the learning-curve bands and the notes.
// Rates are fractions (0 to 1), not percent.
std::string results_json(const ReportModel& model);

}  // namespace dcuprl
