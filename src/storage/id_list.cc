#include "storage/id_list.h"

namespace hindsight {

std::vector<std::string> SplitIdList(std::string_view list) {
  std::vector<std::string> ids;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = list.find(',', start);
    const std::string_view id = list.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (!id.empty()) ids.emplace_back(id);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return ids;
}

std::string QuoteSomeIds(const std::vector<std::string>& ids, std::size_t max_shown) {
  std::string out;
  for (std::size_t i = 0; i < ids.size() && i < max_shown; ++i)
    out += (i == 0 ? "\"" : ", \"") + ids[i] + '"';
  if (ids.size() > max_shown) out += ", ...";
  return out;
}

}  // namespace hindsight
