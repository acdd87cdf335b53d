#pragma once
// libFuzzer targets (scripts/fuzz-libfuzzer builds them with clang, ASan and UBSan): each writes
// the input to a file in the working folder and reads it as a user's file; an InputError is a
// clean refusal, anything else (another exception, a crash, a sanitizer report) is a finding.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace roadschool::fuzz {

/// Writes the input to "fuzz-input-PID<suffix>" in the working folder and returns its name.
inline std::string WriteInput(const uint8_t* data, size_t size, const char* suffix) {
  static const std::string path = "fuzz-input-" + std::to_string(::getpid()) + suffix;
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

}  // namespace roadschool::fuzz
