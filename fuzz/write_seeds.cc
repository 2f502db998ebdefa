// Writes the seed corpus of every reader (readers.h): OUT/<reader>/seed_<k>,
// valid files made by the project's writers, for the fuzzers to start from.
//
//   v2m_fuzz_write_seeds OUT
#include "readers.h"

#include <cstdio>
#include <exception>
#include <fstream>

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc != 2) {
    std::fprintf(stderr, "usage: v2m_fuzz_write_seeds OUT\n");
    return 2;
  }
  try {
    for (const v2m::fuzz::Reader& reader : v2m::fuzz::Readers()) {
      const fs::path scratch = fs::path(argv[1]) / ".scratch" / reader.name;
      fs::create_directories(scratch);
      const std::vector<std::string> seeds = reader.seeds(scratch);
      const fs::path dir = fs::path(argv[1]) / reader.name;
      fs::create_directories(dir);
      for (std::size_t k = 0; k < seeds.size(); ++k) {
        std::ofstream(dir / ("seed_" + std::to_string(k)), std::ios::binary) << seeds[k];
        reader.read(seeds[k], scratch);  // a seed the reader refuses would be a bug of the seed or the reader
      }
    }
    fs::remove_all(fs::path(argv[1]) / ".scratch");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "v2m_fuzz_write_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
