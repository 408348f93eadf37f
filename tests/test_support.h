#pragma once
// Helpers shared by the test suites: where the shared real data is, temporary
// folders, and running the hdtrack binary.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

namespace hdtrack::test {

// ../shared/data beside the repository, or $HDTRACK_DATA.
inline std::filesystem::path SharedData() {
  if (const char* env = std::getenv("HDTRACK_DATA")) return env;
  return HDTRACK_SHARED_DATA;
}

// Skips the current test with a message when a shared-data path is absent.
#define HDTRACK_REQUIRE_DATA(relative)                                                          \
  do {                                                                                          \
    if (!std::filesystem::exists(::hdtrack::test::SharedData() / (relative)))                  \
      GTEST_SKIP() << "shared data not found: " << (::hdtrack::test::SharedData() / (relative)) \
                   << " (set HDTRACK_DATA to the shared/data folder)";                          \
  } while (0)

// A fresh empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "hdtrack-test-";
    if (info) name += std::string(info->test_suite_name()) + "-" + info->name() + "-";
    // The process id keeps concurrent runs of the same test (other worktrees, CI) apart.
    path_ = std::filesystem::temp_directory_path() /
            (name + std::to_string(::getpid()) + "-" + std::to_string(std::rand()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& leaf) const { return (path_ / leaf).string(); }

 private:
  std::filesystem::path path_;
};

// The whole of a file, as bytes (empty when it cannot be read).
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Writes `text` as the whole of a file.
inline void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Runs the hdtrack binary with arguments (shell syntax); returns the exit code.
// Output goes to `log` when given.
// The exit code scripts/sanitize.sh gives a sanitizer report (UBSAN_OPTIONS / ASAN_OPTIONS
// exitcode): g++ 12's UBSan, linked with ASan, ignores log_path and prints to the child's
// stderr only, and a test expecting the child to fail would take the report for the failure.
inline constexpr int kSanitizerReportExit = 97;

// Runs a shell command and returns its exit code (-1 when it did not exit); a sanitizer
// report's exit code fails the test, quoting the end of `log` (where the report went).
inline int RunChild(const std::string& cmd, const std::string& log = "") {
  const int status = std::system((log.empty() ? cmd : cmd + " > '" + log + "' 2>&1").c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == kSanitizerReportExit) {
    std::string text;
    if (!log.empty()) {
      std::ifstream in(log, std::ios::binary);
      text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (text.size() > 4000) text = "..." + text.substr(text.size() - 4000);
    }
    ADD_FAILURE() << "a sanitizer report (exit " << kSanitizerReportExit << ") from: " << cmd
                  << (log.empty() ? std::string(" (its stderr above)") : "\n" + text);
  }
  return code;
}

inline int RunHdtrack(const std::string& args, const std::string& log = "") {
  return RunChild(std::string(HDTRACK_BINARY) + " " + args, log);
}

}  // namespace hdtrack::test
