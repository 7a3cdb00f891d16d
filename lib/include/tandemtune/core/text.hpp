// Text that goes into a one-line message (docs/reliability.md): whatever a user typed or a file
// held is echoed escaped and truncated, so a message stays one printable line whatever the input.
#pragma once

#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tandemtune {

/// The longest echo of one input (a cell, a value, a key, a path) inside a message [bytes].
inline constexpr std::size_t kMaxEcho = 96;

/// `text` made safe to print inside a one-line message: control characters (newline, tab, ESC,
/// NUL, DEL, …) become C escapes (`\n`, `\t`, `\x1b`, `\0`), a backslash becomes `\\`, bytes that
/// are not UTF-8 become `\xNN`; longer than `max` bytes, it is cut on a character boundary and ends
/// in "...".
std::string Echo(std::string_view text, std::size_t max = kMaxEcho);

/// The longest echo of a path inside a message [bytes]: Linux allows 4096, a message keeps a
/// deep path whole up to here.
inline constexpr std::size_t kMaxPathEcho = 1024;

/// A path made safe to print like Echo, whole up to kMaxPathEcho bytes; a longer one keeps its
/// head and its tail (the file's name) around "...".
std::string EchoPath(std::string_view path);

/// A whole message made one printable line: like Echo, but nothing is cut below `max` bytes and a
/// backslash already in the message is kept (the echoed parts were escaped by Echo).
std::string OneLine(std::string_view message, std::size_t max = 4096);

/// `text` as valid UTF-8: each byte that is not part of a valid sequence becomes U+FFFD.
std::string ValidUtf8(std::string_view text);

/// An input named inside a library's text by its field, the member of the options it fills
/// ("masses", "keep_at_bound"), for each front end to spell as its user calls it (Spellings):
/// the field between the control characters 0x1e and 0x1f, which no echoed input can hold (Echo
/// escapes them). Libraries speak in fields; `--masses` and `masses=` are the front ends'.
std::string Field(std::string_view field);

/// A front end's names of the fields its user fills: the CLI's flags, the Python keywords. A
/// field is named by the table, else by `rule` (the CLI's: "--" and the field with '-' for '_'),
/// else as itself.
class Spellings {
 public:
  using Rule = std::string (*)(std::string_view field);
  Spellings(std::initializer_list<std::pair<std::string_view, std::string_view>> names,
            Rule rule = nullptr);
  /// `text` with every Field(f) in it replaced by f's name here. To be applied before OneLine,
  /// which would escape the markers.
  std::string Spell(std::string_view text) const;
  /// The name of field `f` here.
  std::string NameOf(std::string_view field) const;

 private:
  std::vector<std::pair<std::string, std::string>> names_;
  Rule rule_ = nullptr;
};

}  // namespace tandemtune
