// What every libFuzzer target of fuzz/ demands of a reader of outside data
// (docs/reliability.md, "Fuzzing").
//
// A reader given any bytes either accepts them or refuses them with one of
// the library's own errors (InvalidInput, IoError) whose message is one
// non-empty line. Anything else is a finding and aborts, so that libFuzzer
// saves the input: a crash or sanitizer report (ASan, UBSan), another
// exception type escaping (std::out_of_range, nlohmann's json::exception), a
// message with a line break in it (the CLI prints errors as one line), a hang
// (libFuzzer's -timeout) or runaway memory (-rss_limit_mb). Targets add their
// own oracles on what they accept (a round trip that must be byte-identical,
// a scene that must score).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.h"

namespace hindsight::fuzz {

/// Aborts with `what` and `detail` on stderr: a finding.
[[noreturn]] inline void Finding(std::string_view what, std::string_view detail) {
  std::fprintf(stderr, "hindsight fuzz finding: %.*s: %.*s\n", static_cast<int>(what.size()),
               what.data(), static_cast<int>(detail.size()), detail.data());
  std::abort();
}

/// Runs `read` and returns true when it returned, false when it refused the
/// input with a library error of one non-empty line; aborts otherwise.
template <typename Read>
bool Accepts(Read&& read) {
  try {
    read();
    return true;
  } catch (const InvalidInput& e) {
    const std::string_view m = e.what();
    if (m.empty() || m.find('\n') != std::string_view::npos) Finding("InvalidInput message", m);
  } catch (const IoError& e) {
    const std::string_view m = e.what();
    if (m.empty() || m.find('\n') != std::string_view::npos) Finding("IoError message", m);
  } catch (const std::exception& e) {
    Finding("an exception that is not the library's", e.what());
  }
  return false;
}

/// Aborts unless `a == b` (a round trip that must be byte-identical).
inline void ExpectSame(std::string_view a, std::string_view b, std::string_view what) {
  if (a != b)
    Finding(what, std::string(a.substr(0, 300)) + "  vs  " + std::string(b.substr(0, 300)));
}

/// A file of this process in the temporary folder, rewritten for each input,
/// for the readers that take a path (track loaders, the store). Removed when
/// the process ends normally.
class ScratchFile {
 public:
  explicit ScratchFile(std::string_view name)
      : path_(std::filesystem::temp_directory_path() /
              ("hindsight-fuzz-" + std::to_string(::getpid()) + "-" + std::string(name))) {}
  ~ScratchFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  /// Replaces the file's content with `data`.
  const std::filesystem::path& Write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) Finding("scratch file", "cannot write " + path_.string());
    return path_;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The input as text.
inline std::string_view Text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace hindsight::fuzz
