// PX4's ULog flight logs (the format PX4 documents as "ULog File Format"), read from their bytes:
// every logged topic's numeric fields as time series against the messages' own `timestamp`, the
// values converted to double. No library for it is packaged here, so this is a reader of the
// documented format, bounded by its input: the caller reads the file (with its own size limit) and
// hands over the bytes. Little endian; the definitions (format, info, parameter, flag-bit
// messages) before the data; each data message is one sample of one subscription.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tandemtune/core/status.hpp"

namespace tandemtune {

/// One field of one subscription (topic and instance) as a time series. An array element is its
/// own field, "name[i]"; a field of a nested type is "outer.inner".
struct ULogSeries {
  std::string topic;           ///< the message's name, "vehicle_local_position"
  int instance = 0;            ///< the subscription's multi_id
  std::string field;           ///< "z", "xyz[2]", "control.roll"
  std::vector<double> t_s;     ///< the messages' timestamps [s] (the log's µs / 10⁶)
  std::vector<double> values;  ///< the field's values, in the log's own unit
};

struct ULogData {
  std::uint8_t version = 0;
  std::uint64_t start_us = 0;  ///< the header's timestamp [µs]
  std::vector<ULogSeries> series;
  /// Messages of a type the format does not define, skipped as it asks of a reader (it may
  /// grow new types), by count.
  std::size_t unknown_messages = 0;

  /// The series of topic/field (instance 0 unless given), or nullptr.
  const ULogSeries* Find(std::string_view topic, std::string_view field, int instance = 0) const;
};

/// Parses a whole ULog file. Invalid, with one line naming the byte offset and what is wrong, for
/// a file that is not ULog (its magic), one truncated inside a message, an incompatible flag this
/// reader does not know, a format that names an unknown type or is malformed, a subscription to
/// an undefined format, or data for a subscription never added or shorter than its format.
Status ReadULog(std::string_view bytes, ULogData* out);

/// One line of a ULog mapping: a signal of the calibrate time series (simulate's column name) from
/// one field of one topic's instance, as scale · value + offset (a log in NED, z down, maps to
/// the simulator's up with scale −1) [the signal's unit per the field's].
struct ULogSignal {
  std::string signal, topic;
  int instance = 0;
  std::string field;
  double scale = 1.0, offset = 0.0;
};

/// The mapping file, a CSV with the header `signal,topic,instance,field,scale,offset` and one
/// signal per line. Invalid, with `file: line N: …`, for another header, a wrong cell count, an
/// empty name, an instance that is not a whole number from 0 to 255, a scale or an offset that is
/// not a finite number, or a signal given twice.
Status ParseULogMapping(const std::string& file, std::string_view text,
                        std::vector<ULogSignal>* out);

/// The mapped signals as a time series CSV (`t_s`, then each signal, as simulate names them): at
/// the first signal's sample times, counted from its first sample, and the other signals linearly
/// interpolated there. Invalid, naming the mapping file's line, for a topic or field the log does
/// not have, a series whose times are not strictly ascending, or one that does not cover the first
/// signal's times.
Status ULogTimeSeries(const ULogData& log, const std::string& mapping_file,
                      const std::vector<ULogSignal>& mapping, std::string* csv);

/// Whether a time-series target's file is a ULog flight log (its name ends in .ulg).
bool IsULogFile(std::string_view path);
/// A ULog file's bytes as a time-series target's CSV text: ReadULog (its problems prefixed with
/// the file's name) and ULogTimeSeries through `mapping`, read from `mapping_file`.
Status ULogTargetText(const std::string& file, std::string_view bytes,
                      const std::string& mapping_file, const std::vector<ULogSignal>& mapping,
                      std::string* csv);

}  // namespace tandemtune
