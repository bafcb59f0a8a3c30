#include "dbc_parser.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "dbc_tokenizer.h"

namespace lauv::can::detail {
namespace {

// Statements this parser reads.
const std::set<std::string_view> kParsedKeywords = {
    "VERSION", "NS_", "BS_", "BU_", "VAL_TABLE_", "BO_", "SG_", "CM_", "BA_DEF_", "BA_DEF_DEF_", "BA_", "VAL_",
};
// Statements it knows and skips. With kParsedKeywords they end node and receiver lists.
const std::set<std::string_view> kSkippedKeywords = {
    "NS_DESC_", "CAT_DEF_", "CAT_", "FILTER", "EV_", "EV_DATA_", "ENVVAR_DATA_", "SGTYPE_", "SGTYPE_VAL_",
    "BA_DEF_SGTYPE_", "BA_SGTYPE_", "SIG_TYPE_REF_", "SIG_GROUP_", "SIG_VALTYPE_", "SIGTYPE_VALTYPE_", "BO_TX_BU_",
    "BA_DEF_REL_", "BA_REL_", "BA_DEF_DEF_REL_", "BU_SG_REL_", "BU_EV_REL_", "BU_BO_REL_", "SG_MUL_VAL_",
};

// Vector's tools park unassigned signals in this pseudo-message; it is not on the bus.
constexpr std::string_view kIndependentSignalsMessage = "VECTOR__INDEPENDENT_SIG_MSG";

constexpr std::uint32_t kExtendedIdFlag = 0x80000000u;

bool is_keyword(const Token& t) {
  return t.kind == TokenKind::kIdentifier && (kParsedKeywords.count(t.text) > 0 || kSkippedKeywords.count(t.text) > 0);
}

std::uint64_t id_key(std::uint32_t id, bool extended) { return id | (static_cast<std::uint64_t>(extended) << 32); }

// Printable ASCII as is, every other byte as \xHH: a message never carries raw bytes of the file.
std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c >= 0x20 && c < 0x7F) {
      out += c;
    } else {
      out += fmt::format("\\x{:02X}", static_cast<unsigned char>(c));
    }
  }
  return out;
}

std::string describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::kEnd: return "end of file";
    case TokenKind::kString:
      return t.text.size() > 24 ? fmt::format("string \"{}...\"", printable(t.text.substr(0, 24)))
                                : fmt::format("string \"{}\"", printable(t.text));
    case TokenKind::kPunct:
      if (t.text.size() == 1 && (t.text[0] < 0x20 || t.text[0] >= 0x7F))
        return fmt::format("byte 0x{:02X}", static_cast<unsigned char>(t.text[0]));
      return fmt::format("'{}'", t.text);
    default: return fmt::format("'{}'", printable(t.text));
  }
}

// The bits a signal covers, as a mask over the 64-bit data word (bit i = byte i/8, bit i%8),
// for both byte orders. Only called on signals that fit in 8 bytes.
std::uint64_t signal_bit_mask(const SignalDef& s) {
  std::uint64_t mask = 0;
  std::uint32_t bit = s.start_bit;
  for (std::uint32_t i = 0; i < s.length; ++i) {
    mask |= std::uint64_t{1} << bit;
    if (s.byte_order == ByteOrder::kIntel) {
      ++bit;
    } else if (bit % 8 == 0) {  // Motorola: from the MSB down its byte, then the next byte's bit 7
      bit += 15;
    } else {
      --bit;
    }
  }
  return mask;
}

std::string_view without_plus(std::string_view text) { return !text.empty() && text.front() == '+' ? text.substr(1) : text; }

template <typename T>
bool parse_whole(std::string_view text, T& value) {
  text = without_plus(text);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

// "M" (multiplexer) or "m<N>" / "m<N>M" (multiplexed): the indicator between signal name and ':'.
bool is_multiplex_indicator(std::string_view text) {
  if (text == "M") return true;
  if (text.size() < 2 || text.front() != 'm') return false;
  std::string_view digits = text.substr(1);
  if (digits.back() == 'M') digits.remove_suffix(1);
  return !digits.empty() && std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& source_name)
      : source_name_(source_name), tokens_(tokenize(text, source_name)) {}

  ParsedDbc run() {
    while (peek().kind != TokenKind::kEnd) parse_statement();
    if (out_.messages.empty() && skipped_message_ids_.empty())
      throw DbcError(source_name_, 0, "no message (BO_) defined: not a DBC file, or an empty one");
    settle_bitrate();
    return std::move(out_);
  }

 private:
  // --- token access ---------------------------------------------------------------------
  const Token& peek(std::size_t ahead = 0) const { return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)]; }
  const Token& take() {
    const Token& t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  bool peek_punct(char c) const { return peek().kind == TokenKind::kPunct && peek().text[0] == c; }
  bool peek_identifier() const { return peek().kind == TokenKind::kIdentifier; }

  // --- errors ---------------------------------------------------------------------------
  [[noreturn]] void fail_at_line(int line, const std::string& message) const {
    throw DbcError(source_name_, line, context_.empty() ? message : context_ + ": " + message);
  }
  [[noreturn]] void fail(const Token& at, const std::string& message) const { fail_at_line(at.line, message); }
  // Something is missing before the next token: when that token starts a new line, the
  // statement ended early, so the previous line is the one to fix.
  [[noreturn]] void fail_expected(const std::string& what) const {
    const Token& next = peek();
    const int line = next.first_on_line && pos_ > 0 ? tokens_[pos_ - 1].end_line : next.line;
    fail_at_line(line, fmt::format("expected {}, got {}", what, describe(next)));
  }

  // --- expectations ---------------------------------------------------------------------
  void expect_punct(char c, std::string_view where) {
    if (!peek_punct(c)) fail_expected(fmt::format("'{}' {}", c, where));
    take();
  }
  void expect_semicolon() { expect_punct(';', "at the end of the statement"); }
  std::string expect_identifier(std::string_view what) {
    if (!peek_identifier()) fail_expected(std::string(what));
    return take().text;
  }
  std::string expect_string(std::string_view what) {
    if (peek().kind != TokenKind::kString) fail_expected(fmt::format("{} (a quoted string)", what));
    return take().text;
  }
  std::uint64_t expect_unsigned(std::string_view what) {
    std::uint64_t value = 0;
    if (peek().kind != TokenKind::kNumber || !parse_whole(peek().text, value)) fail_expected(fmt::format("{} (a non-negative integer)", what));
    take();
    return value;
  }
  std::int64_t expect_integer(std::string_view what) {
    std::int64_t value = 0;
    if (peek().kind != TokenKind::kNumber || !parse_whole(peek().text, value)) fail_expected(fmt::format("{} (an integer)", what));
    take();
    return value;
  }
  double expect_number(std::string_view what) {
    double value = 0;
    if (peek().kind != TokenKind::kNumber || !parse_whole(peek().text, value)) fail_expected(fmt::format("{} (a number)", what));
    take();
    return value;
  }

  // --- lookups for references (CM_, BA_, VAL_) ------------------------------------------
  // nullptr: the message is one this parser skips on purpose (references to it are fine).
  MessageDef* referenced_message(const Token& at, std::uint64_t raw_id) {
    if (skipped_message_ids_.count(raw_id) > 0) return nullptr;
    const bool extended = (raw_id & kExtendedIdFlag) != 0;
    const auto it = message_by_id_.find(id_key(static_cast<std::uint32_t>(raw_id & ~std::uint64_t{kExtendedIdFlag}), extended));
    if (raw_id > std::numeric_limits<std::uint32_t>::max() || it == message_by_id_.end()) fail(at, fmt::format("unknown message ID {}", raw_id));
    return &out_.messages[it->second];
  }
  SignalDef* referenced_signal(const Token& at, MessageDef* message, const std::string& name) {
    if (message == nullptr) return nullptr;
    for (SignalDef& s : message->signals) {
      if (s.name == name) return &s;
    }
    fail(at, fmt::format("message '{}' has no signal '{}'", message->name, name));
  }
  NodeDef& referenced_node(const Token& at, const std::string& name) {
    for (NodeDef& n : out_.nodes) {
      if (n.name == name) return n;
    }
    fail(at, fmt::format("unknown node '{}'", name));
  }

  // --- statements -----------------------------------------------------------------------
  void parse_statement() {
    const Token& keyword_token = peek();
    context_.clear();
    if (keyword_token.kind != TokenKind::kIdentifier) {
      fail(keyword_token, fmt::format("expected a keyword (BO_, SG_, CM_, ...), got {}", describe(keyword_token)));
    }
    const std::string keyword = take().text;
    context_ = keyword;
    if (keyword == "VERSION") {
      out_.version = expect_string("the version after VERSION");
    } else if (keyword == "NS_") {
      parse_new_symbols();
    } else if (keyword == "BS_") {
      parse_bit_timing();
    } else if (keyword == "BU_") {
      parse_nodes();
    } else if (keyword == "VAL_TABLE_") {
      parse_value_table();
    } else if (keyword == "BO_") {
      parse_message(keyword_token.line);
    } else if (keyword == "SG_") {
      parse_signal(keyword_token.line);
    } else if (keyword == "CM_") {
      parse_comment();
    } else if (keyword == "BA_DEF_") {
      parse_attribute_definition();
    } else if (keyword == "BA_DEF_DEF_") {
      parse_attribute_default();
    } else if (keyword == "BA_") {
      parse_attribute();
    } else if (keyword == "VAL_") {
      parse_value_descriptions();
    } else {
      // Known but not needed statements are skipped quietly; anything else is worth a word:
      // a file cut mid-keyword ("SG" for "SG_") would otherwise lose a signal unnoticed.
      if (kSkippedKeywords.count(keyword) == 0)
        out_.warnings.push_back(fmt::format("{}:{}: unknown keyword '{}' skipped (up to its ';' or the next statement)",
                                            source_name_, keyword_token.line, printable(keyword)));
      skip_statement();
    }
  }

  // Up to its ';', or to the next line that starts with a keyword (statements without ';').
  void skip_statement() {
    while (true) {
      const Token& t = peek();
      if (t.kind == TokenKind::kEnd) return;
      if (t.kind == TokenKind::kPunct && t.text == ";") {
        take();
        return;
      }
      if (t.first_on_line && is_keyword(t)) return;
      take();
    }
  }

  // NS_ : followed by the (indented) list of symbols the file may use: nothing to keep. The
  // list ends at a statement keyword in column 0, or at one followed by ':' ("BS_:", "BU_:").
  void parse_new_symbols() {
    expect_punct(':', "after NS_");
    while (peek_identifier()) {
      const Token& t = peek();
      const bool statement_follows = kParsedKeywords.count(t.text) > 0 &&
                                     ((t.first_on_line && t.column == 0) || (peek(1).kind == TokenKind::kPunct && peek(1).text == ":"));
      if (statement_follows) return;
      take();
    }
  }

  // BS_: [bitrate [: BTR1, BTR2]]
  void parse_bit_timing() {
    expect_punct(':', "after BS_");
    if (peek().kind != TokenKind::kNumber) return;
    const Token& at = peek();
    const std::uint64_t bitrate = expect_unsigned("the bit rate");
    if (bitrate > std::numeric_limits<std::uint32_t>::max()) fail(at, fmt::format("bit rate {} out of range", bitrate));
    out_.bitrate_bit_s = static_cast<std::uint32_t>(bitrate);
    bit_timing_line_ = at.line;
    if (peek_punct(':')) {
      take();
      expect_unsigned("BTR1");
      expect_punct(',', "between BTR1 and BTR2");
      expect_unsigned("BTR2");
    }
  }

  void parse_nodes() {
    expect_punct(':', "after BU_");
    while (peek_identifier() && !is_keyword(peek()) && !(peek().first_on_line && peek().column == 0)) {
      const Token& at = peek();
      NodeDef node;
      node.name = take().text;
      for (const NodeDef& n : out_.nodes) {
        if (n.name == node.name) fail(at, fmt::format("duplicate node '{}'", node.name));
      }
      out_.nodes.push_back(std::move(node));
    }
  }

  // Pairs of integer value and quoted description, up to ';'.
  std::map<std::int64_t, std::string> parse_value_pairs() {
    std::map<std::int64_t, std::string> pairs;
    while (!peek_punct(';')) {
      const std::int64_t value = expect_integer("a value or ';'");
      pairs[value] = expect_string(fmt::format("the description of value {}", value));
    }
    take();
    return pairs;
  }

  void parse_value_table() {
    const Token& at = peek();
    const std::string name = expect_identifier("the value table's name");
    context_ = fmt::format("VAL_TABLE_ '{}'", name);
    if (out_.value_tables.count(name) > 0) fail(at, "duplicate value table");
    out_.value_tables[name] = parse_value_pairs();
  }

  // BO_ id name: dlc transmitter
  void parse_message(int line) {
    const Token& id_token = peek();
    const std::uint64_t raw_id = expect_unsigned("the message ID");
    const std::string name = expect_identifier("the message name");
    context_ = fmt::format("BO_ '{}'", name);
    expect_punct(':', "after the message name");
    const Token& dlc_token = peek();
    const std::uint64_t dlc = expect_unsigned("the DLC");
    const std::string transmitter = expect_identifier("the transmitter");

    if (name == kIndependentSignalsMessage) {
      skipped_message_ids_.insert(raw_id);
      current_message_ = kSkippedMessage;
      return;
    }
    if (raw_id > std::numeric_limits<std::uint32_t>::max()) fail(id_token, fmt::format("message ID {} out of range", raw_id));
    const bool extended = (raw_id & kExtendedIdFlag) != 0;
    const auto id = static_cast<std::uint32_t>(raw_id & ~std::uint64_t{kExtendedIdFlag});
    if (extended && id > 0x1FFFFFFFu) fail(id_token, fmt::format("extended ID 0x{:X} exceeds 29 bits", id));
    if (!extended && id > 0x7FFu) {
      fail(id_token, fmt::format("ID {} (0x{:X}) exceeds 11 bits (an extended ID has bit 31 set in a DBC)", id, id));
    }
    if (dlc > 8) fail(dlc_token, fmt::format("DLC {} exceeds 8 bytes (CAN FD is not supported)", dlc));
    if (const auto it = message_by_id_.find(id_key(id, extended)); it != message_by_id_.end()) {
      fail(id_token, fmt::format("duplicate message ID {} (0x{:X}), already used by '{}' on line {}", id, id,
                                 out_.messages[it->second].name, message_lines_[it->second]));
    }
    if (const auto it = message_by_name_.find(name); it != message_by_name_.end()) {
      fail(id_token, fmt::format("duplicate message name, already defined on line {}", message_lines_[it->second]));
    }

    MessageDef message;
    message.id = id;
    message.extended = extended;
    message.name = name;
    message.length = static_cast<std::uint8_t>(dlc);
    message.transmitter = transmitter;
    message_by_id_[id_key(id, extended)] = out_.messages.size();
    message_by_name_[name] = out_.messages.size();
    message_lines_.push_back(line);
    current_message_ = static_cast<std::ptrdiff_t>(out_.messages.size());
    out_.messages.push_back(std::move(message));
  }

  // SG_ name [M|mN] : start|length@order sign (factor,offset) [min|max] "unit" receivers
  void parse_signal(int line) {
    SignalDef signal;
    signal.name = expect_identifier("the signal name");
    context_ = fmt::format("SG_ '{}'", signal.name);
    if (peek_identifier() && is_multiplex_indicator(peek().text)) {
      fail(peek(), fmt::format("multiplexing not supported (multiplexer indicator '{}')", peek().text));
    }
    expect_punct(':', "after the signal name");
    const std::uint64_t start_bit = expect_unsigned("the start bit");
    expect_punct('|', "after the start bit");
    const Token& length_token = peek();
    const std::uint64_t length = expect_unsigned("the length");
    expect_punct('@', "after start|length");
    if (peek().kind != TokenKind::kNumber || (peek().text != "0" && peek().text != "1")) {
      fail_expected("the byte order 0 (Motorola) or 1 (Intel) after '@'");
    }
    signal.byte_order = take().text == "1" ? ByteOrder::kIntel : ByteOrder::kMotorola;
    if (!peek_punct('+') && !peek_punct('-')) fail_expected("'+' (unsigned) or '-' (signed) after the byte order");
    signal.is_signed = take().text == "-";
    expect_punct('(', "before factor,offset");
    const Token& factor_token = peek();
    signal.factor = expect_number("the factor");
    expect_punct(',', "after the factor");
    signal.offset = expect_number("the offset");
    expect_punct(')', "after the offset");
    expect_punct('[', "before minimum|maximum");
    signal.minimum = expect_number("the minimum");
    expect_punct('|', "after the minimum");
    signal.maximum = expect_number("the maximum");
    expect_punct(']', "after the maximum");
    signal.unit = expect_string("the unit");
    parse_receivers(signal.receivers);

    if (current_message_ == kNoMessage) fail_at_line(line, "SG_ outside a message (no BO_ before it)");
    if (current_message_ == kSkippedMessage) return;
    MessageDef& message = out_.messages[static_cast<std::size_t>(current_message_)];
    if (length < 1 || length > 64) fail(length_token, fmt::format("length {}: a signal has 1 to 64 bits", length));
    if (signal.factor == 0.0) fail(factor_token, "factor 0: every raw value would be the offset");
    if (signal.minimum > signal.maximum)
      fail_at_line(line, fmt::format("minimum {} is above maximum {}", signal.minimum, signal.maximum));
    signal.start_bit = static_cast<std::uint32_t>(std::min<std::uint64_t>(start_bit, std::numeric_limits<std::uint32_t>::max()));
    signal.length = static_cast<std::uint32_t>(length);
    if (!signal_fits(signal, message.length)) {
      fail_at_line(line, fmt::format("{} bits from start bit {} ({}) do not fit in the {}-byte message '{}'", length, start_bit,
                                     signal.byte_order == ByteOrder::kIntel ? "Intel" : "Motorola", message.length, message.name));
    }
    if (message.find_signal(signal.name) != nullptr) fail_at_line(line, fmt::format("duplicate signal name in message '{}'", message.name));
    const std::uint64_t bits = signal_bit_mask(signal);
    for (const SignalDef& other : message.signals) {
      if ((signal_bit_mask(other) & bits) != 0)
        fail_at_line(line, fmt::format("overlaps signal '{}' in message '{}' (both use bit {})", other.name, message.name,
                                       __builtin_ctzll(signal_bit_mask(other) & bits)));
    }
    message.signals.push_back(std::move(signal));
  }

  // Comma-separated (some writers use spaces), on the SG_'s line.
  void parse_receivers(std::vector<std::string>& receivers) {
    auto receiver_follows = [&] { return peek_identifier() && !is_keyword(peek()) && !peek().first_on_line; };
    if (!receiver_follows()) return;
    receivers.push_back(take().text);
    while (true) {
      if (peek_punct(',')) {
        take();
        receivers.push_back(expect_identifier("a receiver after ','"));
      } else if (receiver_follows()) {
        receivers.push_back(take().text);
      } else {
        return;
      }
    }
  }

  // CM_ "text"; | CM_ BU_ node "text"; | CM_ BO_ id "text"; | CM_ SG_ id signal "text"; | CM_ EV_ name "text";
  void parse_comment() {
    if (peek().kind == TokenKind::kString) {
      if (!out_.comment.empty()) out_.comment += '\n';
      out_.comment += take().text;
      expect_semicolon();
      return;
    }
    const Token& object_token = peek();
    const std::string object = expect_identifier("BU_, BO_, SG_, EV_ or a string after CM_");
    if (object == "BU_") {
      const Token& at = peek();
      const std::string name = expect_identifier("the node name");
      context_ = fmt::format("CM_ BU_ {}", name);
      NodeDef& node = referenced_node(at, name);
      node.comment = expect_string("the comment");
    } else if (object == "BO_") {
      const Token& at = peek();
      const std::uint64_t raw_id = expect_unsigned("the message ID");
      context_ = fmt::format("CM_ BO_ {}", raw_id);
      MessageDef* message = referenced_message(at, raw_id);
      std::string text = expect_string("the comment");
      if (message != nullptr) message->comment = std::move(text);
    } else if (object == "SG_") {
      const Token& at = peek();
      const std::uint64_t raw_id = expect_unsigned("the message ID");
      const Token& signal_token = peek();
      const std::string signal_name = expect_identifier("the signal name");
      context_ = fmt::format("CM_ SG_ {} {}", raw_id, signal_name);
      SignalDef* signal = referenced_signal(signal_token, referenced_message(at, raw_id), signal_name);
      std::string text = expect_string("the comment");
      if (signal != nullptr) signal->comment = std::move(text);
    } else if (object == "EV_") {
      expect_identifier("the environment variable");
      expect_string("the comment");
    } else {
      fail(object_token, fmt::format("expected BU_, BO_, SG_, EV_ or a string after CM_, got {}", describe(object_token)));
    }
    expect_semicolon();
  }

  // BA_DEF_ [BU_|BO_|SG_|EV_] "name" INT min max | HEX min max | FLOAT min max | STRING | ENUM "a","b";
  void parse_attribute_definition() {
    if (peek_identifier()) {
      const Token& object_token = peek();
      const std::string object = take().text;
      if (object != "BU_" && object != "BO_" && object != "SG_" && object != "EV_") {
        fail(object_token, fmt::format("expected BU_, BO_, SG_, EV_ or the attribute name, got {}", describe(object_token)));
      }
    }
    const std::string name = expect_string("the attribute name");
    context_ = fmt::format("BA_DEF_ \"{}\"", name);
    const Token& type_token = peek();
    const std::string type = expect_identifier("the attribute type (INT, HEX, FLOAT, STRING or ENUM)");
    if (type == "INT" || type == "HEX" || type == "FLOAT") {
      expect_number("the minimum");
      expect_number("the maximum");
    } else if (type == "ENUM") {
      std::vector<std::string> labels;
      while (peek().kind == TokenKind::kString) {
        labels.push_back(take().text);
        if (!peek_punct(',')) break;
        take();
      }
      enum_labels_[name] = std::move(labels);
    } else if (type != "STRING") {
      fail(type_token, fmt::format("unknown attribute type '{}' (INT, HEX, FLOAT, STRING or ENUM)", type));
    }
    expect_semicolon();
  }

  // BA_DEF_DEF_ "name" value;
  void parse_attribute_default() {
    const std::string name = expect_string("the attribute name");
    context_ = fmt::format("BA_DEF_DEF_ \"{}\"", name);
    if (peek().kind != TokenKind::kNumber && peek().kind != TokenKind::kString) fail_expected("the default value");
    take();
    expect_semicolon();
  }

  // BA_ "name" [BU_ node | BO_ id | SG_ id signal | EV_ name] value;
  void parse_attribute() {
    const std::string name = expect_string("the attribute name");
    context_ = fmt::format("BA_ \"{}\"", name);
    MessageDef* message = nullptr;
    NodeDef* node = nullptr;
    const bool object_given = peek_identifier();
    if (object_given) {
      const Token& object_token = peek();
      const std::string object = take().text;
      if (object == "BU_") {
        const Token& at = peek();
        node = &referenced_node(at, expect_identifier("the node name"));
      } else if (object == "BO_") {
        const Token& at = peek();
        message = referenced_message(at, expect_unsigned("the message ID"));
      } else if (object == "SG_") {
        const Token& at = peek();
        MessageDef* owner = referenced_message(at, expect_unsigned("the message ID"));
        const Token& signal_token = peek();
        referenced_signal(signal_token, owner, expect_identifier("the signal name"));
      } else if (object == "EV_") {
        expect_identifier("the environment variable");
      } else {
        fail(object_token, fmt::format("expected BU_, BO_, SG_, EV_ or the value, got {}", describe(object_token)));
      }
    }
    if (peek().kind != TokenKind::kNumber && peek().kind != TokenKind::kString) fail_expected("the attribute value");
    const Token& value = take();
    expect_semicolon();

    if (name == "GenMsgCycleTime" && message != nullptr) {
      message->cycle_time_ms = integral_value<std::uint32_t>(value, "a cycle time in ms (a non-negative integer)");
    } else if (name == "GenMsgSendType" && message != nullptr) {
      message->send_type = value.kind == TokenKind::kString ? value.text : enum_label(name, value);
    } else if (name == "NodeNumber" && node != nullptr) {
      node->node_number = integral_value<int>(value, "a node number (an integer)");
    } else if (name == "Baudrate" && !object_given) {
      baudrate_attribute_ = integral_value<std::uint32_t>(value, "a bit rate in bit/s (a non-negative integer)");
      baudrate_attribute_line_ = value.line;
    }
  }

  // The bit rate is `BS_: 500000` (this project's files, CANdb++) or the network attribute
  // `BA_ "Baudrate" 500000;` (canmatrix, Vector's CAN templates), or both: then they must agree.
  void settle_bitrate() {
    if (!baudrate_attribute_) return;
    if (bit_timing_line_ > 0 && out_.bitrate_bit_s != *baudrate_attribute_) {
      throw DbcError(source_name_, baudrate_attribute_line_,
                     fmt::format("BA_ \"Baudrate\" {} bit/s contradicts BS_: {} on line {}", *baudrate_attribute_,
                                 out_.bitrate_bit_s, bit_timing_line_));
    }
    out_.bitrate_bit_s = *baudrate_attribute_;
  }

  template <typename T>
  T integral_value(const Token& value, std::string_view what) const {
    double number = 0;
    if (value.kind != TokenKind::kNumber || !parse_whole(value.text, number) || std::floor(number) != number ||
        number < static_cast<double>(std::numeric_limits<T>::min()) || number > static_cast<double>(std::numeric_limits<T>::max())) {
      fail(value, fmt::format("expected {}, got {}", what, describe(value)));
    }
    return static_cast<T>(number);
  }

  // An ENUM attribute's value is the index of its label.
  std::string enum_label(const std::string& attribute, const Token& value) const {
    const auto labels = enum_labels_.find(attribute);
    const auto index = integral_value<std::size_t>(value, "an enum index");
    if (labels == enum_labels_.end() || index >= labels->second.size()) {
      fail(value, fmt::format("value {} is not a label index of the ENUM attribute", value.text));
    }
    return labels->second[index];
  }

  // VAL_ id signal value "description" ... ;  (VAL_ of an environment variable: skipped)
  void parse_value_descriptions() {
    if (peek().kind != TokenKind::kNumber) {
      skip_statement();
      return;
    }
    const Token& at = peek();
    const std::uint64_t raw_id = expect_unsigned("the message ID");
    const Token& signal_token = peek();
    const std::string signal_name = expect_identifier("the signal name");
    context_ = fmt::format("VAL_ {} {}", raw_id, signal_name);
    SignalDef* signal = referenced_signal(signal_token, referenced_message(at, raw_id), signal_name);
    auto pairs = parse_value_pairs();
    if (signal != nullptr) signal->value_descriptions = std::move(pairs);
  }

  static constexpr std::ptrdiff_t kNoMessage = -1;
  static constexpr std::ptrdiff_t kSkippedMessage = -2;

  const std::string& source_name_;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::string context_;  // the statement being parsed, for error messages: "SG_ 'Roll'"
  ParsedDbc out_;
  std::ptrdiff_t current_message_ = kNoMessage;  // the BO_ that SG_ lines belong to
  std::unordered_map<std::uint64_t, std::size_t> message_by_id_;
  std::unordered_map<std::string, std::size_t> message_by_name_;
  std::vector<int> message_lines_;
  std::unordered_set<std::uint64_t> skipped_message_ids_;
  std::map<std::string, std::vector<std::string>> enum_labels_;
  int bit_timing_line_ = 0;  // the BS_ with a bit rate (0: none)
  std::optional<std::uint32_t> baudrate_attribute_;
  int baudrate_attribute_line_ = 0;
};

}  // namespace

ParsedDbc parse_dbc(std::string_view text, const std::string& source_name) {
  // Editors on Windows start UTF-8 files with a byte order mark: not part of the DBC.
  constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
  if (text.substr(0, kUtf8Bom.size()) == kUtf8Bom) text.remove_prefix(kUtf8Bom.size());
  return Parser(text, source_name).run();
}

}  // namespace lauv::can::detail
