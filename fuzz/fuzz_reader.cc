// A libFuzzer target for one reader (V2M_FUZZ_READER, set per executable by
// fuzz/CMakeLists.txt): the bytes go through the reader; a v2m::Error is the
// reader refusing bad input, as it must; any other exception is a finding
// (its message would not name the file), reported and aborted on so that
// libFuzzer keeps the input.
#include "readers.h"

#include "v2m/core/error.h"
#include "v2m/core/logging.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

// One scratch folder per process (libFuzzer's -jobs/-workers run several),
// removed at exit; in /dev/shm when there is one (the inputs are rewritten
// at every execution).
const fs::path& Scratch() {
  static const fs::path dir = [] {
    const fs::path root = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    fs::path d = root / ("v2m-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] { std::error_code ec; fs::remove_all(Scratch(), ec); });
    return d;
  }();
  return dir;
}

}  // namespace

// Warnings about odd but readable input (rounded rotations, …) would be
// printed at every execution: only errors are logged.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  v2m::SetLogLevel("error");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const v2m::fuzz::Reader& reader = v2m::fuzz::FindReader(V2M_FUZZ_READER);
  try {
    reader.read(std::string(reinterpret_cast<const char*>(data), size), Scratch());
  } catch (const v2m::Error&) {
    // refused, with a message: the contract
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: an exception that is not a v2m::Error: %s\n", reader.name, e.what());
    std::abort();
  }
  return 0;
}
