#include "dbc_tokenizer.h"

#include "dbc.h"

namespace lauv::can::detail {
namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_identifier_start(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_identifier_char(char c) { return is_identifier_start(c) || is_digit(c); }
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

class Tokenizer {
 public:
  Tokenizer(std::string_view text, const std::string& source_name) : text_(text), source_name_(source_name) {}

  std::vector<Token> run() {
    std::vector<Token> tokens;
    int last_token_end_line = 0;
    while (true) {
      skip_space();
      Token token;
      token.line = line_;
      token.column = static_cast<int>(pos_ - line_start_);
      token.first_on_line = line_ != last_token_end_line;
      if (pos_ >= text_.size()) {
        token.end_line = line_;
        tokens.push_back(std::move(token));
        return tokens;
      }
      read_token(token);
      token.end_line = line_;
      last_token_end_line = line_;
      tokens.push_back(std::move(token));
    }
  }

 private:
  char at(std::size_t i) const { return i < text_.size() ? text_[i] : '\0'; }

  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      line_start_ = pos_ + 1;
    }
    ++pos_;
  }

  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) advance();
  }

  bool number_starts_here() const {
    const char c = at(pos_);
    if (is_digit(c)) return true;
    if (c == '.') return is_digit(at(pos_ + 1));
    if (c == '+' || c == '-') return is_digit(at(pos_ + 1)) || (at(pos_ + 1) == '.' && is_digit(at(pos_ + 2)));
    return false;
  }

  void read_token(Token& token) {
    const std::size_t begin = pos_;
    const char c = text_[pos_];
    if (c == '"') {
      token.kind = TokenKind::kString;
      read_string(token);
    } else if (is_identifier_start(c)) {
      token.kind = TokenKind::kIdentifier;
      while (pos_ < text_.size() && is_identifier_char(text_[pos_])) ++pos_;
      token.text = text_.substr(begin, pos_ - begin);
    } else if (number_starts_here()) {
      token.kind = TokenKind::kNumber;
      read_number();
      token.text = text_.substr(begin, pos_ - begin);
    } else {
      // Everything else is one character: the parser decides what is allowed where.
      token.kind = TokenKind::kPunct;
      token.text = std::string(1, c);
      advance();
    }
  }

  void read_number() {
    if (text_[pos_] == '+' || text_[pos_] == '-') ++pos_;
    while (is_digit(at(pos_)) || at(pos_) == '.') ++pos_;
    // An exponent only when digits follow: "1E-008", but "@1-" stays number + sign.
    const char e = at(pos_);
    if (e == 'e' || e == 'E') {
      std::size_t p = pos_ + 1;
      if (at(p) == '+' || at(p) == '-') ++p;
      if (is_digit(at(p))) {
        pos_ = p;
        while (is_digit(at(pos_))) ++pos_;
      }
    }
  }

  // DBC strings may span lines; \" and \\ are the only escapes (a lone backslash stays).
  void read_string(Token& token) {
    const int start_line = line_;
    advance();  // opening quote
    while (true) {
      if (pos_ >= text_.size()) throw DbcError(source_name_, start_line, "unterminated string");
      const char c = text_[pos_];
      if (c == '"') {
        advance();
        return;
      }
      if (c == '\\' && (at(pos_ + 1) == '"' || at(pos_ + 1) == '\\')) {
        token.text += at(pos_ + 1);
        pos_ += 2;
        continue;
      }
      token.text += c;
      advance();
    }
  }

  std::string_view text_;
  const std::string& source_name_;
  std::size_t pos_ = 0;
  std::size_t line_start_ = 0;
  int line_ = 1;
};

}  // namespace

std::vector<Token> tokenize(std::string_view text, const std::string& source_name) {
  return Tokenizer(text, source_name).run();
}

}  // namespace lauv::can::detail
