// The one-line field error of every log reader (hindsight.deployment/1,
// hindsight.socialnav/1, score tables): where the bad value is, what it is
// and the rule it breaks,
//   "<source>: <subject>: <field> = <value>: <rule>"
// e.g. `demo.json: scene "truck-0007": replans[3].executed = 120: must be in
// [0, 64)`. Field paths hold the log's own keys, so control characters are
// written as escapes: a message is always one line.
#pragma once

#include <string>
#include <string_view>

namespace hindsight {

/// True when `id` holds a control character (a line break, a tab): ids are
/// keys of every table and appear in one-line messages, so none may (the
/// rule for scene ids and for social-navigation deployment ids).
bool HasControlCharacter(std::string_view id);

/// `text` with each control character written as an escape (\n, \t, \r,
/// \x1b).
std::string EscapeControl(std::string_view text);

/// "<source>: <subject>: <field> = <value>: <rule>", without "<subject>: "
/// when `subject` is empty (a document whose id is not known yet); `field`
/// and `value` escaped (EscapeControl). `subject` names the document, e.g.
/// `scene "truck-0007"` or `deployment "case-nominal"`; `value` is as the
/// reader quotes it (BriefJson, storage/json_guard.h, or "<missing>").
std::string FieldError(std::string_view source, std::string_view subject, std::string_view field,
                       std::string_view value, std::string_view rule);

}  // namespace hindsight
