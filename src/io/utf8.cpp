#include "exmo/io/utf8.hpp"

namespace exmo {

std::optional<std::size_t> first_invalid_utf8(std::string_view text) {
  std::size_t k = 0;
  while (k < text.size()) {
    const auto byte = static_cast<unsigned char>(text[k]);
    if (byte < 0x80) {
      ++k;
      continue;
    }
    // The sequence's length and the range of its second byte, which rules out the overlong
    // forms (after 0xE0, 0xF0), the surrogates (after 0xED) and what lies past U+10FFFF
    // (after 0xF4); 0xC0, 0xC1 and 0xF5 to 0xFF begin nothing.
    std::size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;
    if (byte >= 0xC2 && byte <= 0xDF) {
      length = 2;
    } else if (byte >= 0xE0 && byte <= 0xEF) {
      length = 3;
      if (byte == 0xE0) low = 0xA0;
      if (byte == 0xED) high = 0x9F;
    } else if (byte >= 0xF0 && byte <= 0xF4) {
      length = 4;
      if (byte == 0xF0) low = 0x90;
      if (byte == 0xF4) high = 0x8F;
    } else {
      return k;
    }
    if (k + length > text.size()) return k;
    for (std::size_t i = 1; i < length; ++i) {
      const auto next = static_cast<unsigned char>(text[k + i]);
      if (next < (i == 1 ? low : 0x80) || next > (i == 1 ? high : 0xBF)) return k;
    }
    k += length;
  }
  return std::nullopt;
}

}  // namespace exmo
