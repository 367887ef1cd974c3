// Reading inputs and writing outputs: regular files only, text fit for a report, outputs
// inside their folder, groups of files whole or not at all.

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "core/atomic_file.h"
#include "core/input_file.h"
#include "core/output_folder.h"
#include "support/fixtures.h"

namespace sketchbone::testing {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Text, PrintableKeepsUtf8AndEscapesTheRest) {
  EXPECT_TRUE(valid_utf8("café ∂ 🦴"));
  EXPECT_FALSE(valid_utf8("caf\xe9"));
  EXPECT_FALSE(valid_utf8("\xc0\xaf"));          // an overlong '/'
  EXPECT_FALSE(valid_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(valid_utf8("\xf4\x90\x80\x80"));  // past U+10FFFF
  EXPECT_EQ(printable("café"), "café");
  EXPECT_EQ(printable("caf\xe9/x.obj"), "caf\\xE9/x.obj");
  EXPECT_EQ(printable("a\nb\x1b[31m"), "a\\x0Ab\\x1B[31m");  // no terminal escapes
  EXPECT_TRUE(valid_utf8(printable("\xff\xfe\xc3")));
}

TEST(InputFile, OnlyRegularFilesUpToTheCap) {
  TempDir tmp;
  const InputKind kind{"unreadable_thing", "thing", 16};
  const std::string small = tmp.write("small.txt", "0123456789");
  auto ok = read_input_file(small, kind);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(*ok, "0123456789");
  auto refused = [&](const std::string& path, const std::string& says) {
    auto r = read_input_file(path, kind);
    ASSERT_FALSE(r.ok()) << path;
    EXPECT_EQ(r.error().code, "unreadable_thing");
    EXPECT_NE(r.error().message.find(says), std::string::npos) << r.error().message;
    EXPECT_TRUE(valid_utf8(r.error().message));
  };
  refused(tmp.write("big.txt", std::string(17, 'x')), "more than the 16 bytes");
  refused((tmp.path() / "none").string(), "no such file");
  refused(tmp.path().string(), "a folder");
  const fs::path fifo = tmp.path() / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  refused(fifo.string(), "not a regular file");  // and does not block
  refused("/dev/zero", "not a regular file");
  refused((tmp.path() / "caf\xe9").string(), "caf\\xE9");
  refused("", "no file was named");
}

TEST(OutputFolder, OutputsStayInsideAndInputsAreKept) {
  TempDir tmp;
  const fs::path outside = tmp.path() / "outside", out = tmp.path() / "out";
  fs::create_directories(outside);
  auto folder = OutputFolder::open(out.string());
  ASSERT_TRUE(folder.ok()) << folder.error().message;
  fs::create_directory_symlink(outside, out / "link");
  const std::string input = tmp.write("out/input.obj", "v 0 0 0\n");
  folder->protect(input);
  folder->reserve("report.json");
  auto code = [&](const std::string& name) {
    auto r = folder->resolve(name);
    return r.ok() ? std::string("ok") : r.error().code;
  };
  EXPECT_EQ(code("x.obj"), "ok");
  EXPECT_EQ(code("a/b/x.obj"), "ok");
  EXPECT_FALSE(fs::exists(out / "a"));  // resolving makes nothing ...
  ASSERT_TRUE(folder->make_folders_for(*folder->resolve("a/b/x.obj")).ok());
  EXPECT_TRUE(fs::is_directory(out / "a" / "b"));  // ... until its folders are asked for
  EXPECT_EQ(code("../x.obj"), "invalid_path");
  EXPECT_EQ(code("a/../../x.obj"), "invalid_path");
  EXPECT_EQ(code((outside / "x.obj").string()), "invalid_path");
  EXPECT_EQ(code("link/x.obj"), "invalid_path");  // a symbolic link out
  EXPECT_EQ(code("link/new/x.obj"), "invalid_path");
  EXPECT_FALSE(fs::exists(outside / "new"));
  EXPECT_EQ(code("report.json"), "invalid_path");
  EXPECT_EQ(code("./report.json"), "invalid_path");
  EXPECT_EQ(code("input.obj"), "would_overwrite_input");
  EXPECT_EQ(code("a"), "invalid_path");  // a folder
  EXPECT_EQ(code(""), "invalid_path");
  EXPECT_EQ(code("."), "invalid_path");
  ::link(input.c_str(), (out / "hard.obj").c_str());
  EXPECT_EQ(code("hard.obj"), "would_overwrite_input");  // the same file by another name
  EXPECT_TRUE(fs::is_empty(outside));
  EXPECT_EQ(OutputFolder::open("").error().code, "invalid_path");
  EXPECT_EQ(OutputFolder::open(input).error().code, "invalid_path");  // a file
}

TEST(AtomicFiles, AGroupIsWrittenWholeOrLeavesWhatWasThere) {
  TempDir tmp;
  const fs::path a = tmp.path() / "a.txt", b = tmp.path() / "b.txt", dir = tmp.path() / "d";
  auto text = [](const std::string& t) {
    return [t](const std::string& path) { return static_cast<bool>(std::ofstream(path) << t); };
  };
  ASSERT_TRUE(write_files_atomically({{a.string(), text("a1")}, {b.string(), text("b1")}}).ok());
  EXPECT_EQ(read(a), "a1");
  EXPECT_EQ(read(b), "b1");
  // The second writer fails: neither file changes.
  auto failing = [](const std::string&) { return false; };
  EXPECT_EQ(write_files_atomically({{a.string(), text("a2")}, {b.string(), failing}}).error().code,
            "write_failed");
  EXPECT_EQ(read(a), "a1");
  EXPECT_EQ(read(b), "b1");
  // The second rename fails (a folder is in the way) after the first one succeeded: the
  // first file is put back as it was, and a target that did not exist is removed again.
  fs::create_directories(dir);
  auto failed = write_files_atomically({{a.string(), text("a3")}, {dir.string(), text("d")}});
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(read(a), "a1");
  EXPECT_EQ(failed.error().message.find("Success"), std::string::npos) << failed.error().message;
  const fs::path c = tmp.path() / "c.txt";
  EXPECT_FALSE(write_files_atomically({{c.string(), text("c")}, {dir.string(), text("d")}}).ok());
  EXPECT_FALSE(fs::exists(c));
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_FALSE(e.path().filename().string().starts_with(".sketchbone-tmp")) << e.path();
}

}  // namespace
}  // namespace sketchbone::testing
