// libFuzzer target: the session reader and the replay of what it reads. The bytes are a
// session file; it is run as `sketchbone run` runs it, into a scratch folder, with its
// mesh replaced by a small bundled cylinder (so that a run takes milliseconds). A finding
// is a crash, a sanitizer report, a leak, a run past the time or memory limit, or a run
// that breaks the contract: an exit status other than 0, 1 or 2, a report that is not
// whole UTF-8 JSON, or a file written outside the scratch folder's output.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/input_file.h"
#include "core/shapes.h"
#include "session/run.h"
#include "session/session.h"

namespace {

namespace fs = std::filesystem;
using namespace sketchbone;

struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("sketchbone-fuzz-" + std::to_string(::getpid()));
  fs::path session = dir / "in" / "session.json";
  fs::path out = dir / "out";
  Mesh cylinder = std::move(make_builtin("cylinder", {600})->mesh);
  Scratch() { fs::create_directories(dir / "in"); }
  ~Scratch() { fs::remove_all(dir); }
};

Scratch& scratch() {
  static Scratch s;  // one folder and one mesh for the whole fuzzing run
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Scratch& s = scratch();
  {
    std::ofstream f(s.session, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  fs::remove_all(s.out);
  session::RunHooks hooks;
  hooks.open = [&](const session::MeshSource& source) {
    return session::Session::open(s.cylinder, source);
  };
  const auto outcome = session::run_session_file(s.session.string(), s.out.string(), hooks);
  if (outcome.exit_code < 0 || outcome.exit_code > 2) __builtin_trap();
  if (!valid_utf8(outcome.report_json)) __builtin_trap();
  const auto report = nlohmann::json::parse(outcome.report_json, nullptr, false);
  if (report.is_discarded() || report.value("format", "") != "sketchbone-report/1")
    __builtin_trap();
  if (report.value("ok", false) != (outcome.exit_code == 0)) __builtin_trap();
  // Nothing but the session and the output folder in the scratch folder.
  for (const auto& e : fs::directory_iterator(s.dir))
    if (e.path() != s.dir / "in" && e.path() != s.out) __builtin_trap();
  for (const auto& e : fs::directory_iterator(s.dir / "in"))
    if (e.path() != s.session) __builtin_trap();
  return 0;
}
