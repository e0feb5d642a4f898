#include "storage/failure_list.h"

#include <sstream>

#include "core/error.h"
#include "storage/atomic_file.h"

namespace hindsight {

void WriteFailureList(const std::string& path, const std::vector<std::string>& ids) {
  for (const std::string& id : ids) {
    const char* why = nullptr;
    if (id.empty())
      why = "must not be empty";
    else if (id.front() == '#')
      why = "must not start with '#' (a comment line)";
    else if (id.back() == ' ')
      why = "must not end in a space";
    else if (id.find_first_of("\r\n") != std::string::npos)
      why = "must not hold a line break";
    if (why != nullptr)
      ThrowInvalid("{}: id {:?}: {}: a failure list holds one id a line", path, id, why);
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    for (const std::string& id : ids) out << id << '\n';
  });
}

std::vector<std::string> ReadFailureList(const std::string& path) {
  std::istringstream in(ReadWholeFile(path));
  std::vector<std::string> ids;
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty() && line[0] != '#') ids.push_back(line);
  }
  return ids;
}

}  // namespace hindsight
