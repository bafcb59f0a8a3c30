// Internal to the DBC parser: splits DBC text into tokens, each with the line it starts on.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace lauv::can::detail {

enum class TokenKind { kIdentifier, kNumber, kString, kPunct, kEnd };

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string text;            // a string token holds its contents, escapes resolved
  int line = 0;                // 1-based line the token starts on
  int end_line = 0;            // differs from line for a string that spans lines
  int column = 0;              // 0-based
  bool first_on_line = false;  // no token before it on its line (a statement usually starts here)
};

// The last token is always kEnd. Throws DbcError on an unterminated string.
std::vector<Token> tokenize(std::string_view text, const std::string& source_name);

}  // namespace lauv::can::detail
