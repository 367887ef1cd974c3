#pragma once
// Session files and reports (../shared/SESSION_FORMAT.md, version 1): `sketchbone run`
// replays a session file into a folder and writes report.json there.

#include <string>

namespace sketchbone::deform {

struct RunOutcome {
  int exit_code = 0;        // 0 every step succeeded; 2 a step failed; 1 unusable input
  std::string report_json;  // what was written to report.json
};

/// Replays a session file: loads its mesh, runs its steps in order and writes
/// out_dir/report.json (always, atomically) plus the files its steps name, relative to
/// out_dir. A failed step stops the run; no file of a later step is written.
RunOutcome run_session_file(const std::string& session_path, const std::string& out_dir);

}  // namespace sketchbone::deform
