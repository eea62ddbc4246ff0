// The one check of UTF-8 text, for every reader that refuses other bytes before a parser sees
// them: a URDF file (import_urdf) and a request body (`exmo serve`).
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace exmo {

//! The offset of the first byte of `text` that does not begin a well-formed UTF-8 sequence, or
//! nothing when all of it is UTF-8. Strict, as RFC 3629 has it: overlong forms, surrogates
//! (U+D800 to U+DFFF), code points past U+10FFFF, a continuation byte without its lead and a
//! sequence cut short by the end of the text count as invalid, at the offset of their first byte.
//! A NUL byte is valid UTF-8; a caller that refuses it looks for it itself.
std::optional<std::size_t> first_invalid_utf8(std::string_view text);

}  // namespace exmo
