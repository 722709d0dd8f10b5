// Text from a file as it may appear in an error message: a damaged or binary file must not put
// raw bytes (terminal control codes) on the user's terminal.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace mavtrack {

/// `text` with every byte outside printable ASCII as \xNN, cut to `max` bytes of it ("..." after).
inline std::string printable(std::string_view text, std::size_t max = 40) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (text.size() > max) out += "...";
  return out;
}

}  // namespace mavtrack
