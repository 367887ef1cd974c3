#include "core/output_folder.h"

#include <algorithm>

#include "core/input_file.h"

namespace sketchbone {

namespace fs = std::filesystem;

namespace {

// Whether `path` lies strictly inside `folder` (both real, normal paths).
bool strictly_inside(const fs::path& path, const fs::path& folder) {
  auto p = path.begin();
  for (auto f = folder.begin(); f != folder.end(); ++f, ++p) {
    if (f->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *f) return false;
  }
  return p != path.end();
}

}  // namespace

Result<OutputFolder> OutputFolder::open(const std::string& path) {
  if (path.empty())
    return make_error("invalid_path", "no output folder was named: give --out a folder");
  if (path.find('\0') != std::string::npos)
    return make_error("invalid_path", "the output folder's name has a NUL character");
  // Every call takes an error_code: a link loop or a name too long is an answer, not a throw.
  std::error_code ec;
  fs::create_directories(path, ec);
  std::error_code status_ec;
  const auto status = fs::status(path, status_ec);
  if (!fs::is_directory(status)) {
    const bool exists = fs::exists(status);
    const std::string why = exists ? " is a file, not a folder: name a folder"
                                   : " cannot be made: " + (ec ? ec : status_ec).message();
    return make_error(exists ? "invalid_path" : "write_failed",
                      "the output folder " + quoted_path(path) + why);
  }
  OutputFolder folder;
  folder.root_ = fs::canonical(path, ec);
  if (ec)
    return make_error("write_failed", "the output folder " + quoted_path(path) +
                                          " cannot be used: " + ec.message());
  return folder;
}

void OutputFolder::protect(const std::string& path) {
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(path, ec);
  protected_.push_back(ec ? fs::path(path) : real);
}

bool OutputFolder::is_protected(const fs::path& path) const {
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(path, ec);
  for (const auto& p : protected_) {
    if (!ec && real == p) return true;
    std::error_code eq;
    if (fs::equivalent(path, p, eq) && !eq) return true;  // the same file by another name
  }
  return false;
}

void OutputFolder::reserve(const std::string& name) { reserved_.push_back(root_ / name); }

Result<std::string> OutputFolder::resolve(
    const std::string& name, const std::vector<std::string>& also_distinct_from) const {
  const std::string shown = quoted_path(name);
  auto refuse = [&](const std::string& why) {
    return make_error("invalid_path", shown + " " + why);
  };
  if (name.empty() || name.find('\0') != std::string::npos)
    return refuse("is not a file name: name a file inside the output folder");
  const fs::path rel(name);
  if (rel.is_absolute()) return refuse("is absolute: name a file inside the output folder");
  for (const auto& part : rel) {
    if (part == "..") return refuse("goes up out of the output folder: name a file inside it");
  }
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(root_ / rel, ec);
  if (ec) return make_error("write_failed", shown + " cannot be resolved: " + ec.message());
  // Two outputs of one step must not be one file (a link from one name to the other).
  for (const auto& other : also_distinct_from) {
    if (real == fs::path(other))
      return refuse("is the same file as another output of this step: choose another name");
  }
  if (!strictly_inside(real, root_)) {
    return refuse(
        "leads out of the output folder (through a symbolic link): name a file "
        "inside it");
  }
  if (std::find(reserved_.begin(), reserved_.end(), real) != reserved_.end())
    return refuse("is the run's own report: choose another name");
  if (is_protected(real)) {
    return make_error("would_overwrite_input",
                      shown +
                          " is an input of the run: inputs are never overwritten, choose "
                          "another name");
  }
  if (fs::is_directory(real, ec)) return refuse("is a folder: name a file");
  return real.string();
}

Status OutputFolder::make_folders_for(const std::string& path) const {
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec || !fs::is_directory(parent, ec)) {
    return make_error("write_failed", "the folder of " + quoted_path(path) + " cannot be made: " +
                                          (ec ? ec.message() : "a file is in the way"));
  }
  // The folders just made hold no links: the path still resolves inside the folder.
  const fs::path real = fs::weakly_canonical(parent, ec);
  if (ec || real != parent || !(real == root_ || strictly_inside(real, root_)))
    return make_error("invalid_path", quoted_path(path) + " changed while its folders were made");
  return ok_status();
}

}  // namespace sketchbone
