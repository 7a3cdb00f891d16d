// The ULog reader (ulog.hpp) on files this test writes itself by PX4's documented format: the
// header, flag bits, formats with arrays, padding and a nested type, two instances of one topic,
// information and parameter messages, a message type the reader does not know, and the data;
// then every malformed file refused with one line naming the byte and what is wrong.
#include "tandemtune/engine/ulog.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ulog_writer.hpp"

namespace tandemtune {
namespace {

// The payload of a `local: uint64_t timestamp; float[3] xyz; uint8_t[3] _padding0; int16_t mode;
// motor m` message, motor being `uint16_t rpm; bool armed`.
std::string Local(std::uint64_t t_us, float x, float y, float z, std::int16_t mode,
                  std::uint16_t rpm, bool armed) {
  return ULogWriter::Bytes(t_us) + ULogWriter::Bytes(x) + ULogWriter::Bytes(y) +
         ULogWriter::Bytes(z) + std::string(3, '\x7f') + ULogWriter::Bytes(mode) +
         ULogWriter::Bytes(rpm) + ULogWriter::Bytes(static_cast<std::uint8_t>(armed));
}

ULogWriter Example() {
  ULogWriter w;
  w.Flags();
  w.Format("motor:uint16_t rpm;bool armed;");
  w.Format("local:uint64_t timestamp;float[3] xyz;uint8_t[3] _padding0;int16_t mode;motor m;");
  w.Format("att:uint64_t timestamp;double roll;char[4] name;");
  w.Message('I', std::string(1, '\x0d') + "char[3] sys" + "PX4");  // information
  w.Message('P', std::string(1, '\x0d') + "float MPC_Z_P" + ULogWriter::Bytes(1.5f));
  w.Add(0, 7, "local");
  w.Add(1, 9, "local");  // a second instance of the topic
  w.Add(0, 3, "att");
  w.Message('X', "a type the format may define one day");
  w.Data(7, Local(2'000'000, 1.0f, 2.0f, -3.5f, -2, 5000, true));
  w.Data(9, Local(2'000'500, 7.0f, 8.0f, 9.0f, 4, 6000, false));
  w.Data(3, ULogWriter::Bytes(std::uint64_t{2'004'000}) + ULogWriter::Bytes(0.25) + "abcd");
  w.Data(7, Local(2'010'000, 1.5f, 2.5f, -3.25f, 3, 5100, false));
  w.Message('L', std::string(1, '6') + ULogWriter::Bytes(std::uint64_t{2'011'000}) + "hello");
  return w;
}

TEST(ULog, ReadsEveryNumericFieldOfEverySubscriptionAsATimeSeries) {
  ULogData log;
  ASSERT_EQ(ReadULog(Example().bytes(), &log).message(), "");
  EXPECT_EQ(log.version, 1);
  EXPECT_EQ(log.start_us, 1'000'000u);
  EXPECT_EQ(log.unknown_messages, 1u);
  const ULogSeries* z = log.Find("local", "xyz[2]");
  ASSERT_NE(z, nullptr);
  EXPECT_EQ(z->t_s, (std::vector<double>{2e6 * 1e-6, 2.01e6 * 1e-6}));  // µs × 1e-6
  EXPECT_EQ(z->values, (std::vector<double>{-3.5, -3.25}));
  EXPECT_EQ(log.Find("local", "mode")->values, (std::vector<double>{-2, 3}));
  EXPECT_EQ(log.Find("local", "m.rpm")->values, (std::vector<double>{5000, 5100}));
  EXPECT_EQ(log.Find("local", "m.armed")->values, (std::vector<double>{1, 0}));
  // The second instance is its own series.
  const ULogSeries* other = log.Find("local", "xyz[0]", 1);
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(other->values, (std::vector<double>{7.0}));
  EXPECT_EQ(other->t_s, (std::vector<double>{2000500 * 1e-6}));
  EXPECT_EQ(log.Find("att", "roll")->values, (std::vector<double>{0.25}));
  // No series for the timestamp itself, the padding or the strings.
  EXPECT_EQ(log.Find("local", "timestamp"), nullptr);
  EXPECT_EQ(log.Find("local", "_padding0[0]"), nullptr);
  EXPECT_EQ(log.Find("att", "name[0]"), nullptr);
  EXPECT_EQ(log.Find("local", "xyz[3]"), nullptr);
  EXPECT_EQ(log.series.size(), 2u * 6u + 1u);  // xyz×3, mode, m.rpm, m.armed per instance; roll
  // Data appended (incompatible flag bit 0) is read on as more messages.
  ULogWriter appended;
  appended.Flags(1);
  EXPECT_EQ(ReadULog(appended.bytes(), &log).message(), "");
}

TEST(ULog, RefusesEveryMalformedFileWithOneLine) {
  const std::string good = Example().bytes();
  struct Case {
    std::string bytes;
    const char* message;
  };
  const auto with = [](auto build) {
    ULogWriter w;
    w.Flags();
    build(w);
    return w.bytes();
  };
  const Case cases[] = {
      {"", "not a ULog file (its first bytes are not the ULog magic)"},
      {"ULog\x01\x12\x36" + std::string(9, '\0'),
       "not a ULog file (its first bytes are not the ULog magic)"},
      {good.substr(0, good.size() - 3),
       "byte 459: truncated: a 'L' message of 14 bytes runs past the end"},
      {good.substr(0, good.size() - 16), "byte 459: truncated inside a message header"},
      {with([](ULogWriter& w) { w.Message('B', std::string(40, '\0').replace(9, 1, "\x02")); }),
       "byte 59: incompatible flag byte 1 is 0x02, which this reader does not know"},
      {with([](ULogWriter& w) { w.Flags(2); }),
       "byte 59: incompatible flag byte 0 is 0x02, which this reader does not know"},
      {with([](ULogWriter& w) {
         w.Format("a:uint64_t timestamp;quaternion q;");
         w.Add(0, 1, "a");
       }),
       "byte 96: type 'quaternion' is neither a base type nor a defined format"},
      {with([](ULogWriter& w) { w.Format("a:uint64_t timestamp;float;"); }),
       "byte 59: a format field 'float' is not 'type name'"},
      {with([](ULogWriter& w) { w.Format("a:uint64_t timestamp;float[x] v;"); }),
       "byte 59: a format field 'float[x] v' has a malformed array"},
      {with([](ULogWriter& w) { w.Format(":float v;"); }), "byte 59: a format without a name"},
      {with([](ULogWriter& w) {
         w.Format("a:float v;");
         w.Add(0, 1, "a");
       }),
       "byte 72: format 'a' has no uint64_t timestamp field"},
      {with([](ULogWriter& w) {
         w.Format("a:uint64_t timestamp;a inner;");
         w.Add(0, 1, "a");
       }),
       "byte 91: format 'a' nests deeper than 16 levels"},
      {with([](ULogWriter& w) {
         w.Format("a:uint64_t timestamp;uint8_t[60000] v;uint8_t[60000] w;");
         w.Add(0, 1, "a");
       }),
       "byte 117: format 'a' is larger than any message can be"},
      {with([](ULogWriter& w) {
         w.Format("e:");
         w.Format("a:uint64_t timestamp;e[60000] v;");
         w.Add(0, 1, "a");
       }),
       "byte 99: format 'e' is empty"},
      {with([](ULogWriter& w) {
         w.Format("a:uint64_t timestamp;uint8_t[60000] v;");
         for (int i = 0; i < 17; ++i) w.Add(0, static_cast<std::uint16_t>(i), "a");
       }),
       "byte 212: more than 1000000 fields in all subscriptions"},
      {with([](ULogWriter& w) { w.Data(4, std::string(8, '\0')); }),
       "byte 59: data for msg_id 4, which no subscription added"},
      {with([](ULogWriter& w) {
         w.Format("a:uint64_t timestamp;double v;");
         w.Add(0, 1, "a");
         w.Data(1, std::string(12, '\0'));
       }),
       "byte 99: data of 'a' is 12 bytes, its format 16"},
  };
  for (const Case& c : cases) {
    ULogData log;
    log.version = 99;
    EXPECT_EQ(ReadULog(c.bytes, &log).message(), c.message);
    EXPECT_EQ(log.version, 99);  // nothing of a refused file is kept
  }
}

}  // namespace
}  // namespace tandemtune

namespace tandemtune {
namespace {

// The fuzzer's seed (tests/fuzz_corpus/ulog) is a file the reader accepts, with its samples.
TEST(ULog, TheFuzzersSeedIsAValidLog) {
  std::ifstream in(std::string(TANDEMTUNE_SOURCE_DIR) + "/tests/fuzz_corpus/ulog/example.ulg",
                   std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ULogData log;
  ASSERT_EQ(ReadULog(bytes, &log).message(), "");
  ASSERT_NE(log.Find("local", "m.rpm"), nullptr);
  EXPECT_EQ(log.Find("local", "m.rpm")->values, (std::vector<double>{5000, 5100}));
}

}  // namespace
}  // namespace tandemtune
