#pragma once
// Outputs are written whole or not at all: to a temporary file beside the target, then
// renamed over it (rename is atomic within one file system).

#include <functional>
#include <string>

#include "selection/result.h"

namespace sketchbone {

/// A temporary path in the target's folder that keeps the target's extension (writers
/// that choose the format by extension still work on it).
std::string temporary_path_for(const std::string& target);

/// Calls write(tmp) and renames tmp onto target when it returned true; removes tmp
/// otherwise. @return ok, or Error{write_failed}
Status write_atomically(const std::string& target,
                        const std::function<bool(const std::string& tmp)>& write);

/// Writes text to path atomically.
Status write_text_atomically(const std::string& target, const std::string& text);

}  // namespace sketchbone
