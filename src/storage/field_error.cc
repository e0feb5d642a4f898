#include "storage/field_error.h"

#include <fmt/format.h>

#include <algorithm>

namespace hindsight {

namespace {

bool IsControl(char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }

}  // namespace

bool HasControlCharacter(std::string_view id) {
  return std::any_of(id.begin(), id.end(), IsControl);
}

std::string EscapeControl(std::string_view text) {
  if (!HasControlCharacter(text)) return std::string(text);
  std::string out;
  for (const char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (IsControl(c)) {
      out += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
    } else {
      out += c;
    }
  }
  return out;
}

std::string FieldError(std::string_view source, std::string_view subject, std::string_view field,
                       std::string_view value, std::string_view rule) {
  return fmt::format("{}: {}{}{} = {}: {}", source, subject, subject.empty() ? "" : ": ",
                     EscapeControl(field), EscapeControl(value), rule);
}

}  // namespace hindsight
