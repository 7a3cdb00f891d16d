// A writer of PX4 ULog files by the documented format, for tests that read them back.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace tandemtune {

// A ULog file, message by message, little endian as the format is.
class ULogWriter {
 public:
  explicit ULogWriter(std::uint64_t start_us = 1'000'000) {
    bytes_ = std::string("\x55\x4c\x6f\x67\x01\x12\x35", 7);
    bytes_.push_back('\x01');  // version
    Put(start_us);
  }

  template <class T>
  static std::string Bytes(T v) {
    std::string s(sizeof v, '\0');
    std::memcpy(s.data(), &v, sizeof v);
    return s;
  }
  template <class T>
  void Put(T v) {
    bytes_ += Bytes(v);
  }

  void Message(char type, const std::string& body) {
    Put(static_cast<std::uint16_t>(body.size()));
    bytes_.push_back(type);
    bytes_ += body;
  }
  void Flags(std::uint8_t incompat0 = 0) {
    std::string body(40, '\0');
    body[8] = static_cast<char>(incompat0);
    Message('B', body);
  }
  void Format(const std::string& text) { Message('F', text); }
  void Add(std::uint8_t instance, std::uint16_t id, const std::string& topic) {
    Message('A', std::string(1, static_cast<char>(instance)) + Bytes(id) + topic);
  }
  void Data(std::uint16_t id, const std::string& payload) { Message('D', Bytes(id) + payload); }

  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

}  // namespace tandemtune
