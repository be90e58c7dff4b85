// The JSON report of `eogs eval` (schemas/eval_report.schema.json, schema_version "1.0").
#pragma once

#include "eval/dsm_evaluation.h"

#include <string>

namespace eogs::eval {

inline constexpr const char* kEvalReportSchemaVersion = "1.0";

// The report as a JSON document (pretty-printed; NaN values become null).
std::string EvalReportJson(const EvalReport& report);

// Writes EvalReportJson(report) to `path` under a temporary name in the same folder, then renames
// it, so `path` is either complete or untouched. Throws IoError "eval: cannot write '<path>': ...".
void WriteEvalReport(const std::string& path, const EvalReport& report);

}  // namespace eogs::eval
