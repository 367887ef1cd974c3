#pragma once
// Inputs are read whole, from regular files only, up to a size cap: a FIFO, a device, a
// folder or a file that keeps growing is refused before any reader sees a byte of it.

#include <cstddef>
#include <string>
#include <string_view>

#include "core/result.h"

namespace sketchbone {

/// What is being read, for the error: its code and what a person calls it.
struct InputKind {
  std::string error_code;  // e.g. "unreadable_mesh"
  std::string noun;        // e.g. "mesh"
  std::size_t max_bytes;   // larger files are refused
};

/// Reads a regular file whole.
/// @return its bytes, or Error{kind.error_code} saying why (no such file, a folder, not a
///         regular file, permission, larger than the cap)
Result<std::string> read_input_file(const std::string& path, const InputKind& kind);

/// Checks that a path names a regular file (a symbolic link to one is one) without
/// opening it. @return ok, or Error{kind.error_code} saying why
Status check_input_file(const std::string& path, const InputKind& kind);

/// The text with every byte that is not part of valid UTF-8, and every control
/// character, written as \xHH: fit for a report (JSON is UTF-8) and a terminal, and
/// the original bytes still readable from it.
std::string printable(std::string_view text);

/// A path for a message: printable() in single quotes.
std::string quoted_path(std::string_view path);

/// Whether the text is valid UTF-8.
bool valid_utf8(std::string_view text);

/// A byte count for a person: "512 bytes", "3.2 MB", "1.0 GB".
std::string byte_size(std::size_t bytes);

}  // namespace sketchbone
