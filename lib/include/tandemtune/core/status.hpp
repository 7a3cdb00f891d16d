// What a check or a job of the libraries returns in place of a bare string: ok, or why not, with
// the kind of "not" a front end maps to its own outcome (the CLI's exit codes, Python's
// exceptions). The message is one line in the libraries' language: an input is named by its field
// (text.hpp's Field), which each front end spells as its user calls it.
#pragma once

#include <string>
#include <string_view>
#include <utility>

namespace tandemtune {

/// The outcome of a check (an option struct's Validate, a parser) or of a job.
///
///     if (Status s = options.Validate(); !s.ok()) return s;
///
/// A default-constructed Status is ok; an ok Status has an empty message and no field.
class [[nodiscard]] Status {
 public:
  enum class Code {
    kOk,
    kInvalid,      ///< an input is wrong (a value, a file's content, a combination): nothing done
    kInterrupted,  ///< a stop was asked (a signal, a deadline): nothing kept
    kFailed,       ///< the work itself failed (the disk, a tool it runs): not the input's fault
  };

  Status() = default;

  /// An input is wrong. `message` is the whole line ("line 4: mass_kg: expected a number").
  static Status Invalid(std::string message) { return {Code::kInvalid, {}, std::move(message)}; }
  /// One named input is wrong: the line is Field(field) + ": " + what, and field() is `field`.
  static Status InvalidField(std::string_view field, std::string_view what);
  static Status Interrupted(std::string message = "interrupted") {
    return {Code::kInterrupted, {}, std::move(message)};
  }
  static Status Failed(std::string message) { return {Code::kFailed, {}, std::move(message)}; }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  /// The field of the input that is wrong, when the problem is one input's; "" otherwise.
  const std::string& field() const { return field_; }
  /// The one line ("" when ok), its fields marked for the front end to spell.
  const std::string& message() const { return message_; }

  /// The same status with "<context>: " before its message (nothing when ok).
  Status WithContext(std::string_view context) const;
  /// The same status naming `field` as the input that is wrong (its message unchanged), for a
  /// message whose field is not at its start ("<gain> follower.d_z: must be >= 0").
  Status WithField(std::string_view field) const;

  friend bool operator==(const Status&, const Status&) = default;

 private:
  Status(Code code, std::string field, std::string message)
      : code_(code), field_(std::move(field)), message_(std::move(message)) {}
  Code code_ = Code::kOk;
  std::string field_;
  std::string message_;
};

}  // namespace tandemtune
