#include "toml_input.hpp"

#include "supercav/io.hpp"
#include "supercav/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <set>
#include <utility>

namespace supercav {

namespace {

// A lexical pass over TOML that knows strings, comments, brackets and where
// keys are, enough to bound the nesting toml++ would build.
class TomlPrecheck {
 public:
  TomlPrecheck(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  void run() {
    if (text_.size() > max_input_bytes) {
      throw InputError(std::string(source_), "file",
                       fmt::format("is larger than {} bytes, the limit for TOML input", max_input_bytes));
    }
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if ((c == '"' || c == '\'') && may_open_string()) {
        skip_string(c);
        key_started_ = true;
        continue;
      }
      ++i_;
      if (static_cast<unsigned char>(c) >= 0x80) refuse("a non-ASCII character outside a string or comment");
      switch (c) {
        case '#':
          if (in_header_) refuse("a comment inside a table header");
          skip_to_line_end();
          break;
        case '\n':
          ++line_;
          if (scopes_.empty()) start_key();
          break;
        case '=':
          value_depth_ = container_depth() + dots_ + 1;
          require(value_depth_);
          in_key_ = false;
          break;
        case '.':
          if (in_key_) require(container_depth() + ++dots_ + 1);
          break;
        case '[':
          if (in_key_ && scopes_.empty() && !key_started_) {
            in_header_ = true;
            key_started_ = true;
            if (i_ < text_.size() && text_[i_] == '[') ++i_;
            if (!header_starts_with_key()) refuse("a table header that does not start with a key");
          } else {
            open('[');
          }
          break;
        case '{':
          open('{');
          start_key();
          break;
        case ',':
          if (!scopes_.empty() && scopes_.back().first == '{') start_key();
          break;
        case ']':
          if (in_header_) {
            table_depth_ = dots_ + 1;
            in_header_ = false;
            in_key_ = false;
            if (i_ < text_.size() && text_[i_] == ']') ++i_;
          } else if (!scopes_.empty()) {
            scopes_.pop_back();
          }
          break;
        case '}':
          if (!scopes_.empty()) scopes_.pop_back();
          in_key_ = false;
          break;
        case ' ':
        case '\t':
        case '\r':
          break;
        default:
          key_started_ = true;
          if (!in_key_) skip_bare_value();
      }
    }
  }

 private:
  [[noreturn]] void refuse(std::string_view what) const {
    throw InputError(std::string(source_), fmt::format("line {}", line_),
                     fmt::format("{}, which supercav does not accept", what));
  }

  void require(int depth) const {
    if (depth > max_toml_depth) {
      throw InputError(std::string(source_), fmt::format("line {}", line_),
                       fmt::format("nested more than {} levels deep", max_toml_depth));
    }
  }

  // Depth of the table or array whose entries are being read.
  int container_depth() const { return scopes_.empty() ? table_depth_ : scopes_.back().second; }

  void start_key() {
    in_key_ = true;
    key_started_ = false;
    dots_ = 0;
  }

  void open(char bracket) {
    // An array element sits one level below the array; a value below its key.
    const int depth = !scopes_.empty() && scopes_.back().first == '[' ? scopes_.back().second + 1 : value_depth_;
    require(depth);
    scopes_.emplace_back(bracket, depth);
    value_depth_ = depth + 1;
  }

  // toml++ 3.3 tests the character after a backslash, or after the blanks and
  // line breaks a line-ending backslash skips, for Unicode whitespace: undefined
  // behaviour for U+00A1 to U+0499 (valid TOML, "a \\<newline>\u00e9", included).
  bool backslash_meets_non_ascii() const {
    std::size_t k = i_ + 1;
    while (k < text_.size() && (text_[k] == ' ' || text_[k] == '\t' || text_[k] == '\r' || text_[k] == '\n')) ++k;
    return k < text_.size() && static_cast<unsigned char>(text_[k]) >= 0x80;
  }

  // The rest of a bare value (number, boolean, date): toml++ scans it up to a
  // space, line break, ']', '}', ',' or '#', quotes and '=' included, testing
  // each character for Unicode whitespace (undefined behaviour for U+00A1 to
  // U+0499), so nothing non-ASCII may come before that end.
  void skip_bare_value() {
    for (; i_ < text_.size(); ++i_) {
      const char c = text_[i_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ']' || c == '}' || c == ',' || c == '#') return;
      if (static_cast<unsigned char>(c) >= 0x80) refuse("a non-ASCII character outside a string or comment");
    }
  }

  // A quote opens a string only where a key or value may begin. Right after a
  // bare value ("0x7\"..."), toml++'s value scan reads on past the quote and
  // meets what follows as bare text, so the pre-check must too.
  bool may_open_string() const {
    if (i_ == 0) return true;
    const char before = text_[i_ - 1];
    return before == ' ' || before == '\t' || before == '\r' || before == '\n' || before == '=' || before == '[' ||
           before == '{' || before == ',' || (before == '.' && in_key_);
  }

  // toml++ 3.3 asserts, instead of reporting, when the first character after
  // "[" or "[[" (and blanks) is neither a key's nor "]" ("[\n", "[=]", "[.a]").
  bool header_starts_with_key() const {
    std::size_t k = i_;
    while (k < text_.size() && (text_[k] == ' ' || text_[k] == '\t')) ++k;
    if (k == text_.size()) return true;  // toml++ reports the unterminated header
    const char c = text_[k];
    // '#' is left to its own, clearer refusal below.
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '"' || c == '\'' || c == ']' ||
           c == '#';
  }

  void skip_to_line_end() {
    while (i_ < text_.size() && text_[i_] != '\n') ++i_;
  }

  // Skips a basic or literal string, one-line or multi-line, counting lines.
  void skip_string(char quote) {
    const bool multi_line = text_.substr(i_, 3) == std::string(3, quote);
    i_ += multi_line ? 3 : 1;
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '\n') {
        if (!multi_line) return;  // toml++ reports the unterminated string
        ++line_;
      }
      if (c == '\\' && quote == '"' && backslash_meets_non_ascii()) {
        refuse("a non-ASCII character after a backslash in a string");
      }
      if (c == '\\' && quote == '"' && i_ + 1 < text_.size() && text_[i_ + 1] != '\n') {
        i_ += 2;
        continue;
      }
      if (c == quote && (!multi_line || text_.substr(i_, 3) == std::string(3, quote))) {
        i_ += multi_line ? 3 : 1;
        // Up to two more quotes may close a multi-line string ("""a"""").
        while (multi_line && i_ < text_.size() && text_[i_] == quote) ++i_;
        return;
      }
      ++i_;
    }
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t i_ = 0;
  int line_ = 1;
  std::vector<std::pair<char, int>> scopes_;  // open arrays and inline tables with their depth
  int table_depth_ = 0;                       // depth of the last [table] header
  int value_depth_ = 1;                       // depth of the value after the last '='
  int dots_ = 0;                              // dots in the key being read
  bool in_key_ = true;
  bool key_started_ = false;
  bool in_header_ = false;
};

// toml++'s description of a parse error on line `line` of `text`, except that a
// plain duplicate gets the key as that line writes it: toml++ garbles it
// ('"sisimulation.duration" '). A clash of kinds ("... as table"), a line with an
// inline table and a quote cut short keep toml++'s words.
std::string parse_error_reason(std::string_view description, std::string_view text, std::size_t line) {
  const bool redefined = description.find("cannot redefine existing") != std::string_view::npos &&
                         description.find(" as ") == std::string_view::npos;
  if (!redefined) return std::string(description);
  for (std::size_t n = 1; n < line && text.find('\n') != std::string_view::npos; ++n) {
    text.remove_prefix(text.find('\n') + 1);
  }
  const std::string_view written = text.substr(0, text.find('\n'));
  std::string_view given = written.substr(0, std::min(written.find('='), written.find('#')));
  while (!given.empty() && std::isspace(static_cast<unsigned char>(given.back()))) given.remove_suffix(1);
  while (!given.empty() && std::isspace(static_cast<unsigned char>(given.front()))) given.remove_prefix(1);
  const bool plain = written.find('{') == std::string_view::npos && !given.empty() &&
                     std::ranges::count(given, '"') % 2 == 0 && std::ranges::count(given, '\'') % 2 == 0;
  if (!plain) return std::string(description);
  return fmt::format("{} is given a second time; a key or table may appear only once", given);
}

}  // namespace

toml::table parse_toml(std::string_view text, std::string_view source) {
  // The byte-order mark some editors put first is not part of the text.
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  TomlPrecheck(text, source).run();
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const std::size_t line = e.source().begin.line;
    throw InputError(std::string(source), fmt::format("line {}", line),
                     parse_error_reason(e.description(), text, line));
  }
}

FieldValue scalar_value(const toml::node& node, std::string_view source, std::string_view key) {
  if (const auto* b = node.as_boolean()) return b->get();
  if (const auto* i = node.as_integer()) return i->get();
  if (const auto* d = node.as_floating_point()) return d->get();
  if (const auto* text = node.as_string()) return text->get();
  const std::string_view kind = node.is_array() ? "an array" : node.is_table() ? "a table" : "a date or time";
  throw InputError(std::string(source), std::string(key),
                   fmt::format("expected a number, boolean or name, got {}", kind));
}

bool is_scenario_table(std::string_view name) {
  const std::vector<std::string> tables = scenario_tables();
  return std::binary_search(tables.begin(), tables.end(), name);
}

std::vector<TomlEntry> dotted_entries(const toml::table& table, std::string_view source,
                                      std::initializer_list<std::string_view> value_words) {
  std::vector<TomlEntry> entries;
  // Iterative, with the tables still to walk on a stack.
  std::vector<std::pair<std::string, const toml::table*>> pending{{"", &table}};
  while (!pending.empty()) {
    auto [prefix, current] = std::move(pending.back());
    pending.pop_back();
    for (const auto& [name, node] : *current) {
      std::string key = prefix.empty() ? std::string(name.str()) : prefix + "." + std::string(name.str());
      const auto* sub = node.as_table();
      const bool is_value = sub && ((sub->empty() && sub->is_inline()) ||
                                    std::any_of(value_words.begin(), value_words.end(),
                                                [&](std::string_view w) { return sub->contains(w); }));
      // An empty [header] that holds no scenario keys is misspelt: an entry, for
      // the caller's unknown-key check.
      const bool misspelt_header = sub && !is_value && sub->empty() && !is_scenario_table(key);
      if (sub && !is_value && !misspelt_header) pending.emplace_back(std::move(key), sub);
      else entries.push_back({std::move(key), &node, name.source().begin});
    }
  }
  std::stable_sort(entries.begin(), entries.end(), [](const TomlEntry& a, const TomlEntry& b) {
    return std::pair(a.position.line, a.position.column) < std::pair(b.position.line, b.position.column);
  });
  std::set<std::string_view> seen;
  for (const TomlEntry& entry : entries) {
    if (!seen.insert(entry.key).second) {
      throw InputError(std::string(source), entry.key,
                       "is given twice (a quoted and a dotted spelling name the same key)");
    }
  }
  return entries;
}

}  // namespace supercav
