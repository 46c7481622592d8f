// A strict well-formedness check of an XML document, enough for the SVG the service writes: one
// root element, matched and nested tags, quoted attributes without '<' or a bare '&', text with
// only the five predefined entities or character references. Returns the first problem found,
// or an empty string.
#pragma once

#include <cctype>
#include <string>
#include <string_view>
#include <vector>

namespace shearbox::test {

inline bool valid_entity(std::string_view s, std::size_t amp) {
  const std::size_t semi = s.find(';', amp);
  if (semi == std::string_view::npos || semi - amp > 10) return false;
  const std::string_view name = s.substr(amp + 1, semi - amp - 1);
  if (name == "amp" || name == "lt" || name == "gt" || name == "quot" || name == "apos")
    return true;
  if (name.size() < 2 || name[0] != '#') return false;
  for (std::size_t k = 1; k < name.size(); ++k)
    if (std::isdigit(static_cast<unsigned char>(name[k])) == 0) return false;
  return true;
}

inline std::string check_text(std::string_view s, std::size_t from, std::size_t to) {
  for (std::size_t k = from; k < to; ++k) {
    if (s[k] == '<') return "'<' in text or attribute at " + std::to_string(k);
    if (s[k] == '&' && !valid_entity(s, k)) return "bare '&' at " + std::to_string(k);
  }
  return "";
}

inline std::string xml_problem(std::string_view s) {
  std::vector<std::string> open;
  std::size_t k = 0;
  int roots = 0;
  if (s.rfind("<?xml", 0) == 0) {
    k = s.find("?>");
    if (k == std::string_view::npos) return "unterminated XML declaration";
    k += 2;
  }
  while (k < s.size()) {
    const std::size_t lt = s.find('<', k);
    const std::size_t text_end = lt == std::string_view::npos ? s.size() : lt;
    if (open.empty()) {
      for (std::size_t i = k; i < text_end; ++i)
        if (std::isspace(static_cast<unsigned char>(s[i])) == 0)
          return "text outside the root at " + std::to_string(i);
    } else if (std::string e = check_text(s, k, text_end); !e.empty()) {
      return e;
    }
    if (lt == std::string_view::npos) break;
    const std::size_t gt = s.find('>', lt);
    if (gt == std::string_view::npos) return "unterminated tag at " + std::to_string(lt);
    std::string_view tag = s.substr(lt + 1, gt - lt - 1);
    k = gt + 1;
    if (!tag.empty() && tag[0] == '/') {
      const std::string name(tag.substr(1));
      if (open.empty() || open.back() != name) return "mismatched </" + name + ">";
      open.pop_back();
      continue;
    }
    const bool empty = !tag.empty() && tag.back() == '/';
    if (empty) tag.remove_suffix(1);
    std::size_t i = 0;
    while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i])) == 0) ++i;
    const std::string name(tag.substr(0, i));
    if (name.empty()) return "tag without a name at " + std::to_string(lt);
    // Attributes: name="value" (or single quotes), separated by white space, each name once.
    std::vector<std::string> seen;
    while (i < tag.size()) {
      while (i < tag.size() && std::isspace(static_cast<unsigned char>(tag[i])) != 0) ++i;
      if (i >= tag.size()) break;
      const std::size_t eq = tag.find('=', i);
      if (eq == std::string_view::npos) return "attribute without a value in <" + name + ">";
      const std::string attr(tag.substr(i, eq - i));
      for (const std::string& a : seen)
        if (a == attr) return "attribute " + attr + " twice in <" + name + ">";
      seen.push_back(attr);
      if (eq + 1 >= tag.size() || (tag[eq + 1] != '"' && tag[eq + 1] != '\''))
        return "unquoted attribute " + attr;
      const std::size_t close = tag.find(tag[eq + 1], eq + 2);
      if (close == std::string_view::npos) return "unterminated attribute " + attr;
      const std::size_t base = lt + 1;
      if (std::string e = check_text(s, base + eq + 2, base + close); !e.empty()) return e;
      i = close + 1;
    }
    if (open.empty() && ++roots > 1) return "more than one root element";
    if (!empty) open.push_back(name);
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (roots != 1) return "no root element";
  return "";
}

}  // namespace shearbox::test
