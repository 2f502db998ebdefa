// The readers under fuzzing (issue 18, docs/fuzzing.md): each takes the
// fuzzer's bytes as the content of one input file (or of a COLMAP model's
// three files, split at kPartSeparator), writes them to a scratch folder and
// reads them back with the project's own reader. A reader may refuse the
// bytes with a v2m::Error — that is its contract for bad input — but any
// other exception, a crash, a leak, undefined behaviour or an allocation
// beyond the fuzzer's limit is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace v2m::fuzz {

// Between the files of a multi-file input (COLMAP cameras | images | points3D).
inline constexpr const char* kPartSeparator = "\n@@v2m@@\n";

struct Reader {
  const char* name;
  // Reads `bytes` as this reader's input, written under `scratch`; throws
  // what the reader throws.
  void (*read)(const std::string& bytes, const std::filesystem::path& scratch);
  // Valid inputs the fuzzer starts from (files the project's writers produce).
  std::vector<std::string> (*seeds)(const std::filesystem::path& scratch);
};

const std::vector<Reader>& Readers();
// The reader called `name`; std::invalid_argument listing the names otherwise.
const Reader& FindReader(const std::string& name);

}  // namespace v2m::fuzz
