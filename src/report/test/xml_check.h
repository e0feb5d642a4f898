// A tiny well-formedness check of XML documents (the SVG and HTML the report
// module writes), for tests: balanced and properly nested tags, quoted
// attributes without duplicates, known entities only, no stray '<' or '&' in
// text; comments, CDATA sections, processing instructions and a DOCTYPE are
// skipped. Header-only so that the CLI tests can use it too.
#pragma once

#include <cctype>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace hindsight::testing {

/// What CheckXml found.
struct XmlCheck {
  std::string error;                    ///< empty when well-formed, else what and the byte offset
  std::map<std::string, int> elements;  ///< element name -> how many
  std::string root;                     ///< name of the root element
  /// Concatenated text content (entities decoded for the five XML ones).
  std::string text;
  bool ok() const { return error.empty(); }
};

inline XmlCheck CheckXml(std::string_view doc) {
  XmlCheck out;
  std::vector<std::string> open;
  std::size_t i = 0;
  int roots = 0;
  auto fail = [&](const std::string& what) {
    out.error = what + " at byte " + std::to_string(i);
    return out;
  };
  auto is_name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' ||
           c == '.';
  };
  // Decodes an entity starting at doc[i] == '&'; false when unknown.
  auto entity = [&](std::string* decoded) {
    const std::size_t end = doc.find(';', i);
    if (end == std::string_view::npos || end - i > 10) return false;
    const std::string_view name = doc.substr(i + 1, end - i - 1);
    static const std::map<std::string_view, char> kNamed{
        {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
    if (const auto it = kNamed.find(name); it != kNamed.end()) {
      *decoded += it->second;
    } else if (name.size() >= 2 && name[0] == '#') {
      for (std::size_t k = 1; k < name.size(); ++k)
        if (!std::isxdigit(static_cast<unsigned char>(name[k])) && name[k] != 'x') return false;
      *decoded += '?';
    } else {
      return false;
    }
    i = end + 1;
    return true;
  };
  while (i < doc.size()) {
    const char c = doc[i];
    if (c == '<') {
      if (doc.substr(i, 4) == "<!--") {
        const std::size_t end = doc.find("-->", i + 4);
        if (end == std::string_view::npos) return fail("unterminated comment");
        i = end + 3;
      } else if (doc.substr(i, 9) == "<![CDATA[") {
        const std::size_t end = doc.find("]]>", i + 9);
        if (end == std::string_view::npos) return fail("unterminated CDATA");
        if (open.empty()) return fail("CDATA outside the root");
        i = end + 3;
      } else if (doc.substr(i, 2) == "<?") {
        const std::size_t end = doc.find("?>", i + 2);
        if (end == std::string_view::npos) return fail("unterminated processing instruction");
        i = end + 2;
      } else if (doc.substr(i, 9) == "<!DOCTYPE") {
        const std::size_t end = doc.find('>', i);
        if (end == std::string_view::npos || roots > 0) return fail("bad DOCTYPE");
        i = end + 1;
      } else if (doc.substr(i, 2) == "</") {
        std::size_t k = i + 2;
        while (k < doc.size() && is_name_char(doc[k])) ++k;
        const std::string name(doc.substr(i + 2, k - i - 2));
        while (k < doc.size() && std::isspace(static_cast<unsigned char>(doc[k]))) ++k;
        if (k >= doc.size() || doc[k] != '>') return fail("bad end tag </" + name);
        if (open.empty() || open.back() != name)
          return fail("end tag </" + name + "> does not match <" +
                      (open.empty() ? std::string("(none)") : open.back()) + ">");
        open.pop_back();
        i = k + 1;
      } else {
        std::size_t k = i + 1;
        while (k < doc.size() && is_name_char(doc[k])) ++k;
        const std::string name(doc.substr(i + 1, k - i - 1));
        if (name.empty()) return fail("'<' not starting a tag");
        if (open.empty() && roots++ > 0) return fail("second root element <" + name + ">");
        if (open.empty()) out.root = name;
        std::set<std::string> attrs;
        i = k;
        while (true) {
          while (i < doc.size() && std::isspace(static_cast<unsigned char>(doc[i]))) ++i;
          if (i >= doc.size()) return fail("unterminated tag <" + name);
          if (doc[i] == '>') {
            open.push_back(name);
            ++i;
            break;
          }
          if (doc.substr(i, 2) == "/>") {
            i += 2;
            break;
          }
          std::size_t a = i;
          while (a < doc.size() && is_name_char(doc[a])) ++a;
          const std::string attr(doc.substr(i, a - i));
          if (attr.empty()) return fail("bad attribute in <" + name);
          if (!attrs.insert(attr).second) return fail("duplicate attribute " + attr);
          i = a;
          if (i + 1 >= doc.size() || doc[i] != '=' || (doc[i + 1] != '"' && doc[i + 1] != '\''))
            return fail("attribute " + attr + " of <" + name + "> not quoted");
          const char quote = doc[i + 1];
          i += 2;
          std::string ignored;
          while (i < doc.size() && doc[i] != quote) {
            if (doc[i] == '<') return fail("'<' in attribute " + attr);
            if (doc[i] == '&') {
              if (!entity(&ignored)) return fail("unknown entity in attribute " + attr);
            } else {
              ++i;
            }
          }
          if (i >= doc.size()) return fail("unterminated attribute " + attr);
          ++i;
        }
        ++out.elements[name];
      }
    } else if (c == '&') {
      if (!entity(&out.text)) return fail("unknown entity");
    } else {
      if (open.empty() && !std::isspace(static_cast<unsigned char>(c)))
        return fail("text outside the root element");
      out.text += c;
      ++i;
    }
  }
  if (!open.empty()) return fail("unclosed <" + open.back() + ">");
  if (roots != 1) return fail("no root element");
  return out;
}

}  // namespace hindsight::testing
