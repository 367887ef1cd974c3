#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/input_file.h"

namespace sketchbone {

namespace fs = std::filesystem;

Result<std::string> temporary_path_for(const std::string& target) {
  // A new file of a unique name beside the target, keeping the end of its name (and so
  // its extension, which writers use to pick the format), short enough for any file
  // system whatever the target's name. Created with O_EXCL (never an existing file, never
  // through a link) and mode 0666 so that the umask applies, as it would to the target.
  const fs::path p(target);
  std::string tail = p.filename().string();
  if (tail.size() > 48) {
    std::size_t cut = tail.size() - 48;  // not inside a UTF-8 sequence
    while (cut < tail.size() && (static_cast<unsigned char>(tail[cut]) & 0xC0) == 0x80) ++cut;
    tail.erase(0, cut);
  }
  std::random_device seed;
  int err = 0;
  for (int attempt = 0; attempt < 100; ++attempt) {
    char tag[16];
    std::snprintf(tag, sizeof tag, "%08x", static_cast<unsigned>(seed()));
    const std::string name =
        (p.parent_path() / (".sketchbone-tmp-" + std::string(tag) + "-" + tail)).string();
    const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return name;
    }
    err = errno;
    if (err != EEXIST) break;
  }
  return make_error("write_failed", "could not write " + quoted_path(target) +
                                        ": no temporary file can be made beside it (" +
                                        std::strerror(err) + ")");
}

namespace {

Error write_error(const std::string& target, const std::string& why) {
  return make_error("write_failed", "could not write " + quoted_path(target) + ": " + why);
}

}  // namespace

Status write_atomically(const std::string& target,
                        const std::function<bool(const std::string& tmp)>& write) {
  return write_files_atomically({{target, write}});
}

Status write_files_atomically(const std::vector<PendingFile>& files) {
  std::vector<std::string> temps;
  std::error_code ec;
  auto remove_all = [&](const std::vector<std::string>& paths) {
    for (const auto& p : paths) fs::remove(p, ec);
  };
  for (const auto& file : files) {
    auto tmp = temporary_path_for(file.target);
    if (!tmp.ok()) {
      remove_all(temps);
      return tmp.error();
    }
    temps.push_back(*tmp);
    bool written = false;
    try {
      written = file.write(temps.back());
    } catch (const std::exception&) {
      written = false;
    }
    if (!written) {
      remove_all(temps);
      return write_error(file.target, "check that its folder exists, is writable and has room");
    }
  }
  // Each target that exists is kept as a backup (a hard link: the file itself stays in
  // place) until every rename has succeeded.
  std::vector<std::string> backups(files.size());
  std::vector<bool> existed(files.size(), false);
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string& target = files[i].target;
    existed[i] = fs::exists(fs::symlink_status(target, ec));
    if (existed[i] && files.size() > 1) {
      // A fresh unique name (made by temporary_path_for, then freed for the link).
      auto backup = temporary_path_for(target);
      if (backup.ok()) {
        backups[i] = *backup;
        ::unlink(backups[i].c_str());
      }
      if (!backup.ok() || ::link(target.c_str(), backups[i].c_str()) != 0) {
        const std::string why = backup.ok() ? std::strerror(errno) : backup.error().message;
        backups[i].clear();
        for (std::size_t k = 0; k < i; ++k)
          if (!backups[k].empty()) fs::remove(backups[k], ec);
        remove_all(temps);
        return write_error(target,
                           "its earlier version cannot be kept while the others are "
                           "written: " +
                               why);
      }
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code rename_ec;
    fs::rename(temps[i], files[i].target, rename_ec);
    if (!rename_ec) continue;
    const std::string why = rename_ec.message();  // before any cleanup overwrites it
    // Put back what was replaced, remove what did not exist.
    for (std::size_t k = 0; k < i; ++k) {
      if (existed[k]) {
        fs::rename(backups[k], files[k].target, ec);
      } else {
        fs::remove(files[k].target, ec);
      }
    }
    for (std::size_t k = i; k < files.size(); ++k)
      if (!backups[k].empty()) fs::remove(backups[k], ec);
    remove_all(std::vector<std::string>(temps.begin() + static_cast<long>(i), temps.end()));
    return write_error(files[i].target, "the finished file could not be moved into place: " + why);
  }
  for (const auto& b : backups)
    if (!b.empty()) fs::remove(b, ec);
  return ok_status();
}

Status write_text_atomically(const std::string& target, const std::string& text) {
  return write_atomically(target, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    return static_cast<bool>(out);
  });
}

}  // namespace sketchbone
