#pragma once
// Outputs are written whole or not at all: to a temporary file beside the target, then
// renamed over it (rename is atomic within one file system).

#include <functional>
#include <string>
#include <vector>

#include "core/result.h"

namespace sketchbone {

/// A new empty file of a unique name in the target's folder that keeps the end of the
/// target's name and so its extension (writers that choose the format by extension still
/// work on it). @return its path, or Error{write_failed}
Result<std::string> temporary_path_for(const std::string& target);

/// Calls write(tmp) and renames tmp onto target when it returned true; removes tmp
/// otherwise. @return ok, or Error{write_failed}
Status write_atomically(const std::string& target,
                        const std::function<bool(const std::string& tmp)>& write);

/// One file of a group written together.
struct PendingFile {
  std::string target;
  std::function<bool(const std::string& tmp)> write;
};

/// Writes every file to a temporary beside its target, then renames them all into
/// place. When any write or rename fails, every target is left as it was before (the
/// files already replaced are put back from backups), and no temporary remains.
/// @return ok, or Error{write_failed}
Status write_files_atomically(const std::vector<PendingFile>& files);

/// Writes text to path atomically.
Status write_text_atomically(const std::string& target, const std::string& text);

}  // namespace sketchbone
