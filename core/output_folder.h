#pragma once
// The folder a run writes into. Every output's path is resolved for real, symbolic links
// followed, and must stay inside the folder; inputs and names the run keeps for itself
// (its report) are never written by a step.

#include <filesystem>
#include <string>
#include <vector>

#include "core/result.h"

namespace sketchbone {

class OutputFolder {
 public:
  /// Opens the folder, creating it when it is missing.
  /// @return the folder, or Error{invalid_path | write_failed}
  static Result<OutputFolder> open(const std::string& path);

  /// The folder's real path.
  const std::filesystem::path& root() const { return root_; }

  /// A file that no output may replace (an input of the run).
  void protect(const std::string& path);
  /// Whether writing `path` would replace a protected file.
  bool is_protected(const std::filesystem::path& path) const;
  /// A name in the folder that only the run itself writes (its report).
  void reserve(const std::string& name);

  /// Where an output named `name`, relative to the folder, is written: a real path
  /// inside the folder (not yet made), and none of `also_distinct_from` (the step's other
  /// outputs, resolved).
  /// @return the path, or Error{invalid_path | would_overwrite_input | write_failed}
  Result<std::string> resolve(const std::string& name,
                              const std::vector<std::string>& also_distinct_from = {}) const;
  /// Makes the folders of a resolved path, just before it is written (so that a step that
  /// fails its checks leaves no folder behind). @return ok, or Error{write_failed | invalid_path}
  Status make_folders_for(const std::string& path) const;

 private:
  std::filesystem::path root_;
  std::vector<std::filesystem::path> protected_;
  std::vector<std::filesystem::path> reserved_;
};

}  // namespace sketchbone
