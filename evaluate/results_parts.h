// A long run kept as small result files, part by part, and the report of the parts there are.
//
// A part (format dcuprl.results_part version 1, written by the workflow's part rule) is a folder:
//   manifest.json                   the profile, this part's number, the whole plan (every part's worlds
//                                   and training seeds), the revision, machine, start, end and wall time,
//                                   each job's seconds, the depth model's sha256, the agents (method, depth
//                                   source, seed), the evaluations it holds and rl_set (the --set
//                                   KEY=VALUE every rl_train job got on top of the profile; optional)
//   eval/<world>/<name>/summary.json   each evaluation's summary (eval_summary.h)
//   rl/<world>/<agent>/eval.csv, episodes.csv   each agent's learning curve and training episodes
//   depth/eval.txt                  the depth network's held-out metrics
// A few hundred kilobytes a part, so the parts of a run that takes longer than one machine session can be
// kept with the results (docs/results/) while the runs folder is not.
//
// Contract: gather_parts reads the parts only; a missing part of the plan is a problem named in the report
// (its worlds and seeds), never an error; a malformed file is an InputError naming the file and the field.
#pragma once
#include <string>
#include <vector>

#include "evaluate/report.h"
#include "evaluate/report_model.h"

namespace dcuprl {

inline constexpr const char* kResultsPartFormat = "dcuprl.results_part";

ReportModel gather_parts(const std::vector<std::string>& part_dirs);

// gather_parts, then the report's figures, index.html, summary.md and results.json into out (no maps or
// videos: the parts keep no episodes).
ReportResult write_parts_report(const std::vector<std::string>& part_dirs, const std::string& out);

}  // namespace dcuprl
