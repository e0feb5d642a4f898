// Import and export of the interchange format `hindsight.deployment/1`
// (docs/method.md §4.1; the user-facing description is docs/format.md).
//
// Reading checks the shape and types of every field (a string where a number
// belongs, a state row that is not 4 numbers, a ragged candidate set,
// non-finite numbers such as 1e999) and then every semantic rule through
// ValidateScene (driving/io/scene_rules.h: the log rules and the reward), and throws InvalidInput
// with one line
//   "<source>: scene "<id>": <field path> = <value>: <rule>"
// ("<source>: ..." before the scene id is known). Unknown keys are ignored;
// `null` for an optional field means absent.
//
// Writing is deterministic: one compact document, keys in the order of the
// docs/method.md §4.1 example, agents in `agents` order inside `states` and `predictions`,
// doubles in their shortest round-trip form. So export -> import -> export is
// byte-identical.
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "driving/log/deployment.h"

namespace hindsight {

/// Parses one `hindsight.deployment/1` document. `source` names where the
/// text came from in error messages (a file name, "demo.jsonl:4").
/// Throws InvalidInput when the text is not JSON (with line and column), is
/// not this format, or breaks a rule of the format.
Deployment ParseDeploymentJson(std::string_view text, const std::string& source);

/// Writes one scene as one compact JSON document (no trailing newline).
/// `indent` >= 0 pretty-prints with that many spaces (not byte-stable
/// against the compact form, but parses to the same scene).
/// Throws InvalidInput (source "export") when `d` breaks ValidateScene.
std::string WriteDeploymentJson(const Deployment& d, int indent = -1);

/// Appends one scene to a JSON Lines stream: its compact document and '\n'.
/// Throws InvalidInput like WriteDeploymentJson, IoError when the stream fails.
void WriteDeploymentJsonLine(const Deployment& d, std::ostream& out);

/// Writes scenes to a file: a path ending in `.json` gets exactly one
/// document (InvalidInput unless scenes.size() == 1), any other path JSON
/// Lines (one document per line). Throws IoError when the file cannot be
/// written.
void WriteDeploymentFile(const std::filesystem::path& path, std::span<const Deployment> scenes);

/// Reads a file of scenes one at a time, so memory holds one scene (and one
/// line) at a time. The file is either one JSON document (possibly
/// pretty-printed over many lines) or JSON Lines: one document per line,
/// blank lines skipped. It is JSON Lines when its first non-blank line is a
/// complete JSON value. Errors of a JSON Lines file name the line:
/// "demo.jsonl:4: ...".
class DeploymentFileReader {
 public:
  /// Opens `path`; throws IoError when it cannot be opened.
  explicit DeploymentFileReader(const std::filesystem::path& path);

  /// Reads the next scene into `*out`; returns false (leaving `*out` alone)
  /// at the end of the file. Throws InvalidInput for a bad scene, IoError
  /// when reading fails.
  bool Next(Deployment* out);

  /// The path as given, used in messages.
  const std::string& path() const { return path_; }

  /// Where the scene last returned by Next came from, as error messages name
  /// it: "demo.jsonl:4" in a JSON Lines file, the path for a single document.
  /// Empty before the first scene.
  const std::string& origin() const { return origin_; }

  /// The 1-based line of the scene last returned by Next (its first line for
  /// a single document); 0 before the first scene.
  std::size_t line_number() const { return scene_line_; }

 private:
  enum class Layout { kUnknown, kSingleDocument, kJsonLines, kDone };

  std::string path_;
  std::ifstream in_;
  Layout layout_ = Layout::kUnknown;
  std::size_t line_number_ = 0;  ///< of the last line read
  std::size_t scene_line_ = 0;   ///< first line of the last scene returned
  std::string origin_;           ///< of the last scene returned
};

/// Reads every scene of a file (see DeploymentFileReader for the layouts).
/// Throws like DeploymentFileReader.
std::vector<Deployment> ReadDeploymentFile(const std::filesystem::path& path);

}  // namespace hindsight
