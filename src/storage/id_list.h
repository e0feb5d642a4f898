// Lists of ids (scene and deployment ids) as users type them and as messages
// show them: a comma-separated list on a command line, and a few ids quoted
// for an "unknown id (known: ...)" line.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hindsight {

/// The items of a comma-separated list in order, empty items skipped:
/// "a,b,,c" is {"a", "b", "c"}, "" and "," are {}. (Ids hold no ',': the
/// formats refuse it.)
std::vector<std::string> SplitIdList(std::string_view list);

/// The first `max_shown` ids, each in double quotes, joined by ", ", with
/// ", ..." when there are more: `"a", "b", ...`. For messages that name an
/// unknown id next to some known ones.
std::string QuoteSomeIds(const std::vector<std::string>& ids, std::size_t max_shown = 4);

}  // namespace hindsight
