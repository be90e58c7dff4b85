#include "io/metadata_text.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <regex>

namespace eogs::io {

std::optional<double> ParseDouble(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r\n\"");
  if (begin == std::string::npos) return std::nullopt;
  const auto end = text.find_last_not_of(" \t\r\n\"");
  const std::string trimmed = text.substr(begin, end - begin + 1);
  char* stop = nullptr;
  const double value = std::strtod(trimmed.c_str(), &stop);
  if (stop == trimmed.c_str() || *stop != '\0') return std::nullopt;
  return value;
}

bool EqualsIgnoringCase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::optional<std::string> NormaliseAcquisitionTime(const std::string& text) {
  std::smatch m;
  static const std::regex compact(R"(^\s*(\d{4})(\d{2})(\d{2})(\d{2})(\d{2})(\d{2})\s*$)");
  static const std::regex spaced(
      R"(^\s*(\d{4})-(\d{2})-(\d{2})[ T](\d{2}):(\d{2}):(\d{2}(?:\.\d+)?)Z?\s*$)");
  if (std::regex_match(text, m, compact) || std::regex_match(text, m, spaced)) {
    return m[1].str() + "-" + m[2].str() + "-" + m[3].str() + "T" + m[4].str() + ":" + m[5].str() +
           ":" + m[6].str() + "Z";
  }
  return std::nullopt;
}

}  // namespace eogs::io
