#include "selection/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <random>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace sketchbone {

namespace fs = std::filesystem;

std::string temporary_path_for(const std::string& target) {
  // A new file of a unique name beside the target, keeping its name (and so its extension,
  // which writers use to pick the format). Created with O_EXCL and mode 0666 so that the
  // umask applies, as it would to the target itself.
  const fs::path p(target);
  std::random_device seed;
  for (int attempt = 0; attempt < 100; ++attempt) {
    char tag[16];
    std::snprintf(tag, sizeof tag, "%08x", static_cast<unsigned>(seed()));
    const std::string name =
        (p.parent_path() / (".sketchbone-tmp-" + std::string(tag) + "-" + p.filename().string()))
            .string();
    const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (fd >= 0) {
      ::close(fd);
      return name;
    }
    if (errno != EEXIST) break;
  }
  return (p.parent_path() / (".sketchbone-tmp-" + p.filename().string())).string();
}

Status write_atomically(const std::string& target,
                        const std::function<bool(const std::string& tmp)>& write) {
  const std::string tmp = temporary_path_for(target);
  bool written = false;
  try {
    written = write(tmp);
  } catch (const std::exception&) {
    written = false;
  }
  std::error_code ec;
  if (!written) {
    fs::remove(tmp, ec);
    return make_error("write_failed", "could not write '" + target +
                                          "': check that its folder exists and is writable");
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return make_error("write_failed",
                      "could not move the finished file onto '" + target + "': " + ec.message());
  }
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
