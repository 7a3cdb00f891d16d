#include "tandemtune/core/text.hpp"

#include <fmt/format.h>

#include "tandemtune/core/internal/hash.hpp"
#include "tandemtune/core/status.hpp"

namespace tandemtune {
namespace {

// The length of the valid UTF-8 sequence starting at text[i], or 0 if there is none.
std::size_t Utf8Length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  std::size_t n = 0;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c >= 0xE0 && c <= 0xEF)
    n = 3;
  else if (c >= 0xF0 && c <= 0xF4)
    n = 4;
  else
    return 0;
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  }
  const unsigned char c1 = byte(i + 1);
  if ((c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 > 0x9F) || (c == 0xF0 && c1 < 0x90) ||
      (c == 0xF4 && c1 > 0x8F)) {
    return 0;  // overlong forms, surrogates, beyond U+10FFFF
  }
  return n;
}

std::string Escape(std::string_view text, std::size_t max, bool escape_backslash, bool cut) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::string piece;
    std::size_t length = 1;
    switch (c) {
      case '\n':
        piece = "\\n";
        break;
      case '\r':
        piece = "\\r";
        break;
      case '\t':
        piece = "\\t";
        break;
      case '\0':
        piece = "\\0";
        break;
      case '\\':
        piece = escape_backslash ? "\\\\" : "\\";
        break;
      default:
        if (c < 0x20 || c == 0x7F) {
          piece = fmt::format("\\x{:02x}", c);
        } else if (c < 0x80) {
          piece = std::string(1, static_cast<char>(c));
        } else if ((length = Utf8Length(text, i)) > 0) {
          piece = std::string(text.substr(i, length));
        } else {
          length = 1;
          piece = fmt::format("\\x{:02x}", c);
        }
    }
    if (out.size() + piece.size() > max) {
      if (cut) out += "...";
      return out;
    }
    out += piece;
    i += length;
  }
  return out;
}

}  // namespace

std::string Echo(std::string_view text, std::size_t max) {
  return Escape(text, max, /*escape_backslash=*/true, /*cut=*/true);
}

std::string EchoPath(std::string_view path) {
  std::string whole = Escape(path, std::string::npos, /*escape_backslash=*/true, /*cut=*/false);
  if (whole.size() <= kMaxPathEcho) return whole;
  // The head and the tail, each cut on a character boundary (not inside an escape's bytes: the
  // escaped text is ASCII but for whole UTF-8 sequences).
  std::size_t head = kMaxPathEcho / 4, tail = whole.size() - (kMaxPathEcho - head - 3);
  while (head > 0 && (static_cast<unsigned char>(whole[head]) & 0xC0) == 0x80) --head;
  while (tail < whole.size() && (static_cast<unsigned char>(whole[tail]) & 0xC0) == 0x80) ++tail;
  return whole.substr(0, head) + "..." + whole.substr(tail);
}

std::string OneLine(std::string_view message, std::size_t max) {
  return Escape(message, max, /*escape_backslash=*/false, /*cut=*/true);
}

std::string ValidUtf8(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = Utf8Length(text, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out += text.substr(i, n);
      i += n;
    }
  }
  return out;
}

std::uint64_t Fnv1a(std::string_view text, std::uint64_t h) {
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string HashText(std::string_view text) {
  return fmt::format("{:016x}", Fnv1a(text));
}

namespace {
constexpr char kFieldStart = '\x1e', kFieldEnd = '\x1f';
}  // namespace

std::string Field(std::string_view field) {
  std::string out(1, kFieldStart);
  out += field;
  out += kFieldEnd;
  return out;
}

Spellings::Spellings(std::initializer_list<std::pair<std::string_view, std::string_view>> names,
                     Rule rule)
    : rule_(rule) {
  for (const auto& [field, name] : names) names_.emplace_back(field, name);
}

std::string Spellings::NameOf(std::string_view field) const {
  for (const auto& [f, name] : names_) {
    if (f == field) return name;
  }
  return rule_ != nullptr ? rule_(field) : std::string(field);
}

std::string Spellings::Spell(std::string_view text) const {
  std::string out;
  out.reserve(text.size());
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t start = text.find(kFieldStart, at);
    if (start == std::string_view::npos) break;
    const std::size_t end = text.find(kFieldEnd, start + 1);
    if (end == std::string_view::npos) break;
    out += text.substr(at, start - at);
    out += NameOf(text.substr(start + 1, end - start - 1));
    at = end + 1;
  }
  out += text.substr(at);
  return out;
}

Status Status::InvalidField(std::string_view field, std::string_view what) {
  std::string message = Field(field);
  message += ": ";
  message += what;
  return {Code::kInvalid, std::string(field), std::move(message)};
}

Status Status::WithContext(std::string_view context) const {
  if (ok()) return *this;
  std::string message(context);
  message += ": ";
  message += message_;
  return {code_, field_, std::move(message)};
}

Status Status::WithField(std::string_view field) const {
  if (ok()) return *this;
  return {code_, std::string(field), message_};
}

}  // namespace tandemtune
