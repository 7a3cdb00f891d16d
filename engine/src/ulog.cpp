#include "tandemtune/engine/ulog.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>

#include "tandemtune/core/text.hpp"
#include "tandemtune/engine/csv_tables.hpp"

namespace tandemtune {
namespace {

constexpr std::array<unsigned char, 7> kMagic = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
constexpr std::size_t kHeader = 16, kMessageHeader = 3;
constexpr int kMaxNesting = 16;
// The fields of all subscriptions together, at most: a bound on the memory and the time a file
// can ask for (PX4's own logs have a few thousand).
constexpr std::size_t kMaxSeries = 1'000'000;

enum class Base {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat,
  kDouble,
  kBool,
  kChar
};

struct BaseType {
  std::string_view name;
  Base base;
  std::size_t size;
};
constexpr BaseType kBaseTypes[] = {
    {"int8_t", Base::kInt8, 1},     {"uint8_t", Base::kUint8, 1},   {"int16_t", Base::kInt16, 2},
    {"uint16_t", Base::kUint16, 2}, {"int32_t", Base::kInt32, 4},   {"uint32_t", Base::kUint32, 4},
    {"int64_t", Base::kInt64, 8},   {"uint64_t", Base::kUint64, 8}, {"float", Base::kFloat, 4},
    {"double", Base::kDouble, 8},   {"bool", Base::kBool, 1},       {"char", Base::kChar, 1}};

// A field of a format as written: its type's name, its own name, its array length (1: none).
struct FieldText {
  std::string type, name;
  std::size_t count = 1;
};

// A numeric leaf of a flattened format: where it lies in a data message's payload after msg_id.
struct Leaf {
  std::string name;
  Base base;
  std::size_t offset;
};

template <class T>
T Load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // little endian, as the format is (x86-64 and ARM64 both)
  return v;
}

double Value(Base base, const unsigned char* p) {
  switch (base) {
    case Base::kInt8:
      return Load<std::int8_t>(p);
    case Base::kUint8:
    case Base::kBool:
    case Base::kChar:
      return Load<std::uint8_t>(p);
    case Base::kInt16:
      return Load<std::int16_t>(p);
    case Base::kUint16:
      return Load<std::uint16_t>(p);
    case Base::kInt32:
      return Load<std::int32_t>(p);
    case Base::kUint32:
      return Load<std::uint32_t>(p);
    case Base::kInt64:
      return static_cast<double>(Load<std::int64_t>(p));
    case Base::kUint64:
      return static_cast<double>(Load<std::uint64_t>(p));
    case Base::kFloat:
      return Load<float>(p);
    case Base::kDouble:
      return Load<double>(p);
  }
  return 0.0;
}

const BaseType* FindBase(std::string_view name) {
  for (const BaseType& b : kBaseTypes) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

class Reader {
 public:
  explicit Reader(std::string_view bytes, ULogData* out)
      : p_(reinterpret_cast<const unsigned char*>(bytes.data())), size_(bytes.size()), out_(out) {}

  Status Read() {
    if (size_ < kHeader || std::memcmp(p_, kMagic.data(), kMagic.size()) != 0) {
      return Status::Invalid("not a ULog file (its first bytes are not the ULog magic)");
    }
    out_->version = p_[7];
    out_->start_us = Load<std::uint64_t>(p_ + 8);
    for (std::size_t at = kHeader; at < size_;) {
      if (size_ - at < kMessageHeader) return Bad(at, "truncated inside a message header");
      const std::size_t length = Load<std::uint16_t>(p_ + at);
      const char type = static_cast<char>(p_[at + 2]);
      const std::size_t body = at + kMessageHeader;
      if (size_ - body < length) {
        return Bad(at, fmt::format("truncated: a '{}' message of {} bytes runs past the end",
                                   Echo(std::string_view(&type, 1)), length));
      }
      if (Status s = Message(at, type, p_ + body, length); !s.ok()) return s;
      at = body + length;
    }
    return {};
  }

 private:
  Status Bad(std::size_t at, std::string_view what) const {
    return Status::Invalid(fmt::format("byte {}: {}", at, what));
  }

  Status Message(std::size_t at, char type, const unsigned char* m, std::size_t n) {
    switch (type) {
      case 'B':
        return Flags(at, m, n);
      case 'F':
        return Format(at, std::string_view(reinterpret_cast<const char*>(m), n));
      case 'A':
        return Subscribe(at, m, n);
      case 'R':
        if (n < 2) return Bad(at, "a remove message without its msg_id");
        subscriptions_.erase(Load<std::uint16_t>(m));
        return {};
      case 'D':
        return Data(at, m, n);
      case 'I':
      case 'M':
      case 'P':
      case 'Q':
      case 'L':
      case 'C':
      case 'S':
      case 'O':
        return {};  // information, parameters, log strings, sync, dropouts: no time series
      default:
        ++out_->unknown_messages;  // the format may grow types; a reader skips what it does not
                                   // know
        return {};
    }
  }

  Status Flags(std::size_t at, const unsigned char* m, std::size_t n) {
    if (n < 16) return Bad(at, "a flag-bits message shorter than its 16 flag bytes");
    // Incompatible flags: bit 0 of the first byte is "data appended", which a sequential reader
    // meets as more messages; any other means this reader cannot read the file.
    for (std::size_t i = 8; i < 16; ++i) {
      const unsigned known = i == 8 ? 1u : 0u;
      if ((m[i] & ~known) != 0) {
        return Bad(at, fmt::format("incompatible flag byte {} is 0x{:02x}, which this reader does "
                                   "not know",
                                   i - 8, m[i]));
      }
    }
    return {};
  }

  // "name:type field;type[n] field;..."
  Status Format(std::size_t at, std::string_view text) {
    const std::size_t colon = text.find(':');
    if (colon == std::string_view::npos || colon == 0) return Bad(at, "a format without a name");
    std::vector<FieldText> fields;
    for (std::size_t start = colon + 1; start < text.size();) {
      std::size_t end = text.find(';', start);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view field = text.substr(start, end - start);
      start = end + 1;
      if (field.empty()) continue;
      const std::size_t space = field.find(' ');
      if (space == std::string_view::npos || space == 0 || space + 1 == field.size()) {
        return Bad(at, fmt::format("a format field '{}' is not 'type name'", Echo(field)));
      }
      FieldText f;
      std::string_view type = field.substr(0, space);
      f.name = std::string(field.substr(space + 1));
      if (const std::size_t bracket = type.find('['); bracket != std::string_view::npos) {
        if (type.back() != ']' || bracket + 2 >= type.size()) {
          return Bad(at, fmt::format("a format field '{}' has a malformed array", Echo(field)));
        }
        std::size_t count = 0;
        for (char c : type.substr(bracket + 1, type.size() - bracket - 2)) {
          if (c < '0' || c > '9' || count > 65535) {
            return Bad(at, fmt::format("a format field '{}' has a malformed array", Echo(field)));
          }
          count = 10 * count + static_cast<std::size_t>(c - '0');
        }
        f.count = count;
        type = type.substr(0, bracket);
      }
      f.type = std::string(type);
      fields.push_back(std::move(f));
    }
    const std::string name(text.substr(0, colon));
    formats_[name] = std::move(fields);
    flat_.clear();  // a format redefined: every layout is made again
    return {};
  }

  // The leaves of format `name` at `offset` with `prefix`; the format's size into *size.
  Status Flatten(std::size_t at, const std::string& name, std::size_t offset,
                 const std::string& prefix, int depth, std::vector<Leaf>& leaves,
                 std::size_t* size) {
    if (depth > kMaxNesting) {
      return Bad(at,
                 fmt::format("format '{}' nests deeper than {} levels", Echo(name), kMaxNesting));
    }
    const auto format = formats_.find(name);
    if (format == formats_.end()) {
      return Bad(at,
                 fmt::format("type '{}' is neither a base type nor a defined format", Echo(name)));
    }
    std::size_t here = offset;
    for (const FieldText& f : format->second) {
      for (std::size_t i = 0; i < f.count; ++i) {
        const std::string leaf =
            prefix + f.name + (f.count > 1 ? fmt::format("[{}]", i) : std::string());
        if (const BaseType* b = FindBase(f.type); b != nullptr) {
          // Padding and strings are no signal.
          if (!f.name.starts_with("_padding") && b->base != Base::kChar) {
            leaves.push_back({leaf, b->base, here});
          }
          here += b->size;
        } else {
          std::size_t nested = 0;
          if (Status s = Flatten(at, f.type, here, leaf + ".", depth + 1, leaves, &nested);
              !s.ok()) {
            return s;
          }
          if (nested == 0) return Bad(at, fmt::format("format '{}' is empty", Echo(f.type)));
          here += nested;
        }
        // A data message holds at most 65535 bytes: a larger format can never be logged.
        if (here - offset > 65535 || leaves.size() > 65535) {
          return Bad(at, fmt::format("format '{}' is larger than any message can be", Echo(name)));
        }
      }
    }
    *size = here - offset;
    return {};
  }

  Status Subscribe(std::size_t at, const unsigned char* m, std::size_t n) {
    if (n < 4) return Bad(at, "a subscription shorter than its multi_id, msg_id and name");
    Subscription s;
    s.instance = m[0];
    const std::uint16_t id = Load<std::uint16_t>(m + 1);
    s.topic = std::string(reinterpret_cast<const char*>(m + 3), n - 3);
    // Each format is laid out once, however many subscriptions it has.
    auto layout = flat_.find(s.topic);
    if (layout == flat_.end()) {
      Layout made;
      if (Status st = Flatten(at, s.topic, 0, "", 0, made.leaves, &made.size); !st.ok()) return st;
      layout = flat_.emplace(s.topic, std::move(made)).first;
    }
    const std::vector<Leaf>& leaves = layout->second.leaves;
    s.size = layout->second.size;
    if (out_->series.size() + leaves.size() > kMaxSeries) {
      return Bad(at, fmt::format("more than {} fields in all subscriptions", kMaxSeries));
    }
    for (const Leaf& l : leaves) {
      if (l.name == "timestamp" && l.base == Base::kUint64) {
        s.timestamp = l.offset;
        continue;
      }
      s.leaves.push_back(l);
      s.series.push_back(out_->series.size());
      out_->series.push_back({s.topic, s.instance, l.name, {}, {}});
    }
    if (!s.timestamp) {
      return Bad(at, fmt::format("format '{}' has no uint64_t timestamp field", Echo(s.topic)));
    }
    subscriptions_[id] = std::move(s);
    return {};
  }

  Status Data(std::size_t at, const unsigned char* m, std::size_t n) {
    if (n < 2) return Bad(at, "a data message without its msg_id");
    const std::uint16_t id = Load<std::uint16_t>(m);
    const auto s = subscriptions_.find(id);
    if (s == subscriptions_.end()) {
      return Bad(at, fmt::format("data for msg_id {}, which no subscription added", id));
    }
    const Subscription& sub = s->second;
    if (n - 2 < sub.size) {
      return Bad(at, fmt::format("data of '{}' is {} bytes, its format {}", Echo(sub.topic), n - 2,
                                 sub.size));
    }
    const unsigned char* payload = m + 2;
    const double t = static_cast<double>(Load<std::uint64_t>(payload + *sub.timestamp)) * 1e-6;
    for (std::size_t k = 0; k < sub.leaves.size(); ++k) {
      ULogSeries& series = out_->series[sub.series[k]];
      series.t_s.push_back(t);
      series.values.push_back(Value(sub.leaves[k].base, payload + sub.leaves[k].offset));
    }
    return {};
  }

  struct Subscription {
    std::string topic;
    int instance = 0;
    std::size_t size = 0;
    std::optional<std::size_t> timestamp;
    std::vector<Leaf> leaves;
    std::vector<std::size_t> series;  ///< each leaf's index in out_->series
  };

  const unsigned char* p_;
  std::size_t size_;
  ULogData* out_;
  std::map<std::string, std::vector<FieldText>> formats_;
  struct Layout {
    std::vector<Leaf> leaves;
    std::size_t size = 0;
  };
  std::map<std::string, Layout> flat_;  ///< the formats laid out so far, by name
  std::map<std::uint16_t, Subscription> subscriptions_;
};

}  // namespace

const ULogSeries* ULogData::Find(std::string_view topic, std::string_view field,
                                 int instance) const {
  for (const ULogSeries& s : series) {
    if (s.topic == topic && s.field == field && s.instance == instance) return &s;
  }
  return nullptr;
}

Status ParseULogMapping(const std::string& file, std::string_view text,
                        std::vector<ULogSignal>* out) {
  std::vector<ULogSignal> mapping;
  const std::vector<std::string_view> lines = CsvLines(text);
  for (std::size_t line = 1; line <= lines.size(); ++line) {
    const std::string_view row = lines[line - 1];
    const auto bad = [&](std::string_view what) {
      return Status::Invalid(fmt::format("{}: line {}: {}", EchoPath(file), line, what));
    };
    if (line == 1) {
      if (row != "signal,topic,instance,field,scale,offset") {
        return bad("the header must be signal,topic,instance,field,scale,offset");
      }
      continue;
    }
    if (row.empty()) continue;
    const std::vector<std::string_view> cells = CsvCells(row);
    if (cells.size() != 6) return bad(fmt::format("expected 6 cells, got {}", cells.size()));
    ULogSignal s;
    s.signal = std::string(cells[0]);
    s.topic = std::string(cells[1]);
    s.field = std::string(cells[3]);
    if (s.signal.empty() || s.topic.empty() || s.field.empty()) {
      return bad("the signal, the topic and the field must not be empty");
    }
    double instance = 0.0;
    if (!CsvNumber(cells[2], &instance).ok() || instance < 0 || instance > 255 ||
        instance != std::floor(instance)) {
      return bad(
          fmt::format("instance: must be a whole number from 0 to 255 (got '{}')", Echo(cells[2])));
    }
    s.instance = static_cast<int>(instance);
    if (Status p = CsvNumber(cells[4], &s.scale); !p.ok()) return bad("scale: " + p.message());
    if (Status p = CsvNumber(cells[5], &s.offset); !p.ok()) return bad("offset: " + p.message());
    for (const ULogSignal& other : mapping) {
      if (other.signal == s.signal) return bad(fmt::format("{} is given twice", Echo(s.signal)));
    }
    mapping.push_back(std::move(s));
  }
  if (mapping.empty()) {
    return Status::Invalid(fmt::format("{}: maps no signal", EchoPath(file)));
  }
  *out = std::move(mapping);
  return {};
}

Status ULogTimeSeries(const ULogData& log, const std::string& mapping_file,
                      const std::vector<ULogSignal>& mapping, std::string* csv) {
  std::vector<const ULogSeries*> series;
  for (std::size_t k = 0; k < mapping.size(); ++k) {
    const ULogSignal& m = mapping[k];
    const auto bad = [&](std::string_view what) {
      return Status::Invalid(fmt::format("{}: line {}: {}", EchoPath(mapping_file), k + 2, what));
    };
    const ULogSeries* s = log.Find(m.topic, m.field, m.instance);
    if (s == nullptr) {
      bool topic = false;
      for (const ULogSeries& any : log.series) topic = topic || any.topic == m.topic;
      return bad(topic ? fmt::format("the log's topic {} has no field {} in instance {}",
                                     Echo(m.topic), Echo(m.field), m.instance)
                       : fmt::format("the log has no topic {}", Echo(m.topic)));
    }
    if (s->t_s.empty())
      return bad(fmt::format("{}.{} has no sample", Echo(m.topic), Echo(m.field)));
    for (std::size_t i = 1; i < s->t_s.size(); ++i) {
      if (!(s->t_s[i] > s->t_s[i - 1])) {
        return bad(fmt::format("{}.{}: its times are not strictly ascending ({} s after {} s)",
                               Echo(m.topic), Echo(m.field), s->t_s[i], s->t_s[i - 1]));
      }
    }
    if (k > 0 &&
        (series[0]->t_s.front() < s->t_s.front() || series[0]->t_s.back() > s->t_s.back())) {
      return bad(
          fmt::format("{}.{} covers {} to {} s of the log, not the first signal's {} to {} s",
                      Echo(m.topic), Echo(m.field), s->t_s.front(), s->t_s.back(),
                      series[0]->t_s.front(), series[0]->t_s.back()));
    }
    series.push_back(s);
  }
  std::string out = "t_s";
  for (const ULogSignal& m : mapping) out += "," + m.signal;
  out += "\n";
  const std::vector<double>& base = series[0]->t_s;
  std::vector<std::size_t> at(series.size(), 0);  // each series' interval, advanced with t
  for (std::size_t i = 0; i < base.size(); ++i) {
    const double t = base[i];
    out += fmt::format("{:.17g}", t - base[0]);
    for (std::size_t k = 0; k < series.size(); ++k) {
      const ULogSeries& s = *series[k];
      double v = s.values[i];
      if (k > 0) {  // linear between the samples around t
        std::size_t& j = at[k];
        while (j + 1 < s.t_s.size() && s.t_s[j + 1] <= t) ++j;
        v = j + 1 < s.t_s.size() ? s.values[j] + (s.values[j + 1] - s.values[j]) * (t - s.t_s[j]) /
                                                     (s.t_s[j + 1] - s.t_s[j])
                                 : s.values[j];
      }
      out += fmt::format(",{:.17g}", mapping[k].scale * v + mapping[k].offset);
    }
    out += "\n";
  }
  *csv = std::move(out);
  return {};
}

bool IsULogFile(std::string_view path) {
  return path.ends_with(".ulg");
}

Status ULogTargetText(const std::string& file, std::string_view bytes,
                      const std::string& mapping_file, const std::vector<ULogSignal>& mapping,
                      std::string* csv) {
  ULogData log;
  if (Status s = ReadULog(bytes, &log); !s.ok()) {
    return Status::Invalid(fmt::format("{}: {}", EchoPath(file), s.message()));
  }
  return ULogTimeSeries(log, mapping_file, mapping, csv);
}

Status ReadULog(std::string_view bytes, ULogData* out) {
  ULogData data;
  if (Status s = Reader(bytes, &data).Read(); !s.ok()) return s;
  *out = std::move(data);
  return {};
}

}  // namespace tandemtune
