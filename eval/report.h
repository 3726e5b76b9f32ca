#pragma once
/// \file report.h
/// The evaluation report: a JSON document whose keys are a contract with tools outside the
/// project (schema in eval/REPORT_SCHEMA.md, versioned by `schema_version`), and a short human
/// summary printed the way the paper prints its tables (CD x1e4, ECD x1e2, OCD / OECD x1e4).

#include "eval/metrics.h"

#include <string>

namespace rfeps::eval {

/// Version of the report schema; bump on any incompatible change of keys or meaning.
inline constexpr int kReportSchemaVersion = 1;

/// Where the inputs came from (written under `inputs`; empty strings are written as null).
struct ReportInputs {
  std::string gt;               ///< GT mesh file
  std::string mesh;             ///< reconstructed mesh file
  std::string points;           ///< consolidated point set file
  std::string features_source;  ///< origin of the GT feature curves ("abc_yml:...", "dihedral:30", a file)
};

/// The report as a JSON string (pretty-printed with `indent` spaces, compact when negative).
std::string report_json(const EvalResult& result, const ReportInputs& inputs, int indent = 2);

/// Writes report_json() to `path` atomically (temporary file + rename); throws IoError.
void write_report(const std::string& path, const EvalResult& result, const ReportInputs& inputs);

/// A few lines for a terminal: the metrics and the ceiling scaled as in the paper, with the
/// conventions that produced them, the special-case flags and the mesh health.
std::string format_summary(const EvalResult& result);

}  // namespace rfeps::eval
