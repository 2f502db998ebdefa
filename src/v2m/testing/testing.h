// Helpers shared by the unit tests: scratch folders, the shared data folder,
// the CLI binary, and small file utilities.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace v2m::testing {

// A fresh, empty folder under the system temp dir, removed on destruction.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// ../shared/data next to the source tree, or $V2M_SHARED_DATA; nullopt when absent.
std::optional<std::filesystem::path> SharedDataDir();

// The built `video2mesh` executable (for end-to-end CLI tests).
std::filesystem::path CliPath();

// Runs a shell command; returns its exit status and captures stdout+stderr.
int RunCommand(const std::string& command, std::string* output = nullptr);

// While alive, the log (spdlog's default logger) goes to a string instead of
// standard error, at level warn and above: for tests of warnings.
class LogCapture {
 public:
  LogCapture();
  ~LogCapture();
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  std::string text() const;

 private:
  struct State;
  State* state_;
};

// prefix + the decimal i ("f3"). Tests use it instead of `"f" + std::to_string(i)`,
// on which GCC 12 warns -Wrestrict from inside libstdc++ (a false positive of
// operator+(const char*, string&&), GCC bug 105329): appending does not warn.
std::string Numbered(const char* prefix, int i);

std::string ReadFileBytes(const std::filesystem::path& path);
void WriteFileBytes(const std::filesystem::path& path, const std::string& bytes);

}  // namespace v2m::testing
