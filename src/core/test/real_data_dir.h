// Test helper shared by the modules' tests: where the real recorded pedestrian
// tracks are. They are public datasets, not part of the repository: the
// environment variable HINDSIGHT_DATA_DIR names the folder that holds their
// `citr/` and `eth_ucy/` folders (docs/socialnav.md, "The real-data folder").
// A test that needs them starts with HINDSIGHT_SKIP_WITHOUT_REAL_DATA() (or a
// fixture skips in SetUp), so without the data it is skipped with one line
// saying what is missing, never failed.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

namespace hindsight::testing {

/// The environment variable that names the real-data folder.
inline constexpr const char* kRealDataVariable = "HINDSIGHT_DATA_DIR";

/// The real-data folder: $HINDSIGHT_DATA_DIR when it is set, non-empty and a
/// folder holding both `citr/` and `eth_ucy/`; nullopt otherwise.
inline std::optional<std::filesystem::path> RealDataDir() {
  const char* value = std::getenv(kRealDataVariable);
  if (value == nullptr || *value == '\0') return std::nullopt;
  const std::filesystem::path dir(value);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir / "citr", ec) ||
      !std::filesystem::is_directory(dir / "eth_ucy", ec))
    return std::nullopt;
  return dir;
}

/// One line: why RealDataDir() is nullopt, what the folder must hold and where
/// the public datasets come from.
inline std::string RealDataSkipMessage() {
  const char* value = std::getenv(kRealDataVariable);
  std::string what;
  if (value == nullptr || *value == '\0') {
    what = std::string(kRealDataVariable) + " is not set";
  } else if (std::error_code ec; !std::filesystem::is_directory(value, ec)) {
    what = std::string(kRealDataVariable) + "=" + value + ": no such folder";
  } else {
    what = std::string(kRealDataVariable) + "=" + value + " lacks citr/ or eth_ucy/";
  }
  return "real-data test skipped: " + what +
         "; set it to the folder that holds citr/ (the CITR dataset, Yang et al., IEEE IV "
         "2019, arXiv:1902.00487) and eth_ucy/ (the ETH and UCY pedestrian sets as "
         "redistributed with the Social-GAN and Trajectron++ benchmarks); see "
         "docs/socialnav.md";
}

}  // namespace hindsight::testing

/// Skips the current test (GTEST_SKIP, one line) when the real data are not
/// available. Use at the top of a test body or of a fixture's SetUp.
#define HINDSIGHT_SKIP_WITHOUT_REAL_DATA()                         \
  do {                                                             \
    if (!::hindsight::testing::RealDataDir())                      \
      GTEST_SKIP() << ::hindsight::testing::RealDataSkipMessage(); \
  } while (0)
