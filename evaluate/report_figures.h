// The files of a report beside its index.html and summary.md, drawn from a gathered model
// (report_model.h): per evaluation a top-down trajectory map (SVG) with a CSV of its crash points and,
// when asked, videos of its first success and first crash; per world the learning curves (SVG and CSV)
// and the results table as CSV; over training seeds, the seeds' moving success with its IQM and the IQM
// band of the periodic evaluation's success (SVG); copies of the depth evaluations' sample sheets.
//
// Contract: writes into request.out only (each file atomically), records the names it wrote in the
// model (relative to request.out) for the renderers, and returns every path written, in the order
// written. A video that cannot be rendered is a problem added to the model, not an error; a world file
// that cannot be loaded is an InputError.
#pragma once
#include <string>
#include <vector>

#include "evaluate/report_model.h"

namespace dcuprl {

std::vector<std::string> write_report_figures(ReportModel& model, const ReportRequest& request);

// Each evaluation's file stem, "<world>_<label>", unique within the report: a label already taken (the
// seeds of one method, two evaluations of one agent) gets "_run<registry id>".
std::vector<std::string> evaluation_file_stems(const std::vector<ReportEvaluation>& evaluations);

}  // namespace dcuprl
