// The error hierarchy of video2mesh.
//
// Every problem caused by the user's input (a missing or corrupt file, an
// inconsistent pose, an empty point set, a degenerate geometry, a bad option)
// is reported by throwing a subclass of v2m::Error whose message names the
// file, the line or field, and what was expected. The CLI maps v2m::Error to
// exit status 2 ("bad input"); anything else that escapes is an internal
// failure (exit status 1).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace v2m {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A file or folder that cannot be opened, read, written or renamed.
class IoError : public Error {
 public:
  using Error::Error;
};

// A file whose content does not follow its format. The message starts with
// "FILE:LINE: " (text formats) or "FILE: at byte OFFSET: " (binary formats).
class FormatError : public Error {
 public:
  using Error::Error;
  static FormatError AtLine(const std::string& file, std::int64_t line, const std::string& what);
  static FormatError AtOffset(const std::string& file, std::int64_t offset, const std::string& what);
};

// Input that is well-formed but geometrically unusable: a singular camera, a
// rotation that is not one, an empty point set, a degenerate triangle set.
class GeometryError : public Error {
 public:
  using Error::Error;
};

// An option or argument outside its valid range.
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

// "640x480": how error messages write an image or map size.
inline std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

}  // namespace v2m
