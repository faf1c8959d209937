// TensorBoard's event files, scalars only, written without TensorFlow: a TFRecord file (per
// record: u64 length, its masked CRC-32C, the bytes, their masked CRC-32C) of tensorflow.Event
// protobuf messages, the first one naming the format ("brain.Event:2"), then one Event per
// (step, tag, value) with a Summary of one simple_value. TensorBoard, tbparse and
// tf.compat.v1.train.summary_iterator read it.
#pragma once

#include <cstdint>
#include <string>

namespace dt {

class EventFile {
 public:
  explicit EventFile(double wall_time_s);  // the unix time the run started
  void scalar(int64_t step, double wall_time_s, const std::string& tag, float value);
  const std::string& bytes() const { return bytes_; }

 private:
  void record(const std::string& event);
  std::string bytes_;
};

// CRC-32C (Castagnoli), as TFRecord checksums it; exposed for the test of known values.
uint32_t crc32c(const void* data, std::size_t size);

}  // namespace dt
