// Guards for reading JSON from outside (logs, score tables): a bound on
// nesting while parsing, and values quoted in error messages within a
// budget. Both exist because nlohmann recurses once per nesting level in
// dump() and when an object's storage grows (ordered_json copies its
// elements), so a hostile value nested 10⁵ deep overflowed the stack.
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace hindsight {

/// The deepest nesting a reader accepts; hindsight's own formats nest 8
/// levels at most (a point of a prediction mode: document, replans, replan,
/// predictions, prediction, modes, mode, point).
inline constexpr int kMaxJsonDepth = 64;

/// Parses `text` into a tree without nlohmann's callback parser, which
/// scans a container's elements each time an object inside it ends (10⁶
/// objects in one array took 220 s to read). Refuses with InvalidInput
///   "<source>: JSON nested deeper than 64 levels: ..." at depth kMaxJsonDepth
///   (the outermost value is at depth 0), and
///   "<source>: <hint()>duplicate key "k" in one JSON object: keys must be unique"
/// (nlohmann would keep the last of two keys silently). nlohmann's own
/// failures (a syntax error: parse_error; a number beyond float64:
/// out_of_range) propagate as its exceptions, for the caller to word.
/// `hint` (may be empty) names the document in the duplicate-key message.
nlohmann::ordered_json ParseBoundedJson(std::string_view text, const std::string& source,
                                        const std::function<std::string()>& hint = {});

/// nlohmann's message without its "[json.exception.parse_error.101] " tag.
inline std::string JsonErrorText(const nlohmann::ordered_json::exception& e) {
  std::string what = e.what();
  const std::size_t start = what.find("] ");
  return start == std::string::npos ? what : what.substr(start + 2);
}

/// ParseBoundedJson, and throws InvalidInput
/// "<source>: not valid JSON: <nlohmann's reason>" for any failure of the
/// parser: a syntax error, a number that overflows float64 ("1e999" is an
/// out_of_range, not a parse_error, in nlohmann), nesting beyond
/// kMaxJsonDepth. Readers that say more about a failure (the deployment
/// reader points at the literal) catch nlohmann's exceptions themselves.
inline nlohmann::ordered_json ParseJsonText(std::string_view text, const std::string& source) {
  try {
    return ParseBoundedJson(text, source);
  } catch (const nlohmann::ordered_json::exception& e) {
    ThrowInvalid("{}: not valid JSON: {}", source, JsonErrorText(e));
  }
}

/// The first `max_chars` characters of the value's compact JSON (what
/// nlohmann's dump() writes), ending in "..." when the value is longer.
/// Written without recursion and stopping once the budget is spent:
/// dump() recurses once per nesting level, so a hostile input nested 10⁵
/// deep overflowed the stack when an error message quoted it.
inline std::string BriefJson(const nlohmann::ordered_json& value, std::size_t max_chars = 60) {
  using Json = nlohmann::ordered_json;
  std::string out;
  struct Frame {
    const Json* node;
    Json::const_iterator next;
  };
  std::vector<Frame> stack;
  auto full = [&] { return out.size() > max_chars; };
  // Writes one value: a scalar whole, a container's opening bracket (its
  // elements follow from the stack).
  auto open = [&](const Json& j) {
    if (j.is_array() || j.is_object()) {
      out += j.is_array() ? '[' : '{';
      stack.push_back({&j, j.cbegin()});
    } else {
      out += j.dump();  // a scalar: no recursion
    }
  };
  open(value);
  while (!stack.empty() && !full()) {
    Frame& f = stack.back();
    if (f.next == f.node->cend()) {
      out += f.node->is_array() ? ']' : '}';
      stack.pop_back();
      continue;
    }
    if (f.next != f.node->cbegin()) out += ',';
    const Json::const_iterator element = f.next++;
    if (f.node->is_object()) out += Json(element.key()).dump() + ':';
    open(*element);  // may invalidate f
  }
  if (out.size() > max_chars) out = out.substr(0, max_chars - 3) + "...";
  return out;
}

}  // namespace hindsight
