// colearn SDK: checkpoints, the binary form of a learner's (or a run's) complete state.
//
// A checkpoint is a list of named records, each a string, a list of integers or a matrix
// of float or double, written as the machine holds them: the raw IEEE-754 bits, so every
// value (NaN payloads, -0, subnormals included) reads back exactly. The file is
// versioned and checksummed (CRC-32 over everything before it); it is portable between
// machines of the same byte order, and a reader on the other byte order refuses it.
//
//     colearn::CheckpointWriter out("learner sgd");
//     out.put_int("state_version", 1);
//     out.put_matrix("W1", weight);               // any float or double Eigen matrix or block
//     std::string bytes = out.bytes();
//
//     colearn::CheckpointReader in(bytes, "run/model.ckpt");   // checks magic, version, checksum
//     in.get_matrix("W1", weight);                // refuses another shape or precision
//
// Layout (version 1; integers in the writer's byte order, which the header records):
//     8 bytes magic "COLNCKPT", u32 format version, u32 byte-order mark 0x01020304,
//     u32 length + bytes of the kind ("learner sgd", "run"), u64 record count, then per
//     record: u32 length + bytes of the name, u8 type, u64 rows, u64 cols, u64 payload
//     bytes, payload (matrices column-major, no padding); last, u32 CRC-32 of all before.
#pragma once

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "colearn/export.hpp"

namespace colearn {

/// The version of the layout above that this SDK writes and reads.
constexpr std::uint32_t kCheckpointFormatVersion = 1;

enum class CheckpointType : std::uint8_t { Bytes = 1, Int64 = 2, Float32 = 4, Float64 = 5 };

/// "bytes", "int64", "float32", "float64".
COLEARN_EXPORT const char* to_string(CheckpointType type);

class COLEARN_EXPORT CheckpointWriter {
 public:
  /// `kind` says what the checkpoint holds ("learner sgd", "run"); readers check it.
  explicit CheckpointWriter(std::string kind);

  void put_string(const std::string& name, const std::string& text);
  void put_int(const std::string& name, std::int64_t value);
  void put_ints(const std::string& name, const std::vector<std::int64_t>& values);
  /// A double as its exact bits (a 1 x 1 float64 record).
  void put_real(const std::string& name, double value);
  /// Any float or double matrix expression (a block of a padded matrix included), stored
  /// column-major with its logical rows and columns.
  template <class Derived>
  void put_matrix(const std::string& name, const Eigen::DenseBase<Derived>& matrix);
  /// A std::mt19937_64's whole state (its standard text form), so that a restored engine
  /// continues the same stream.
  void put_random_engine(const std::string& name, const std::mt19937_64& engine);
  /// A record of `rows * cols` elements of `type` at `data`, column-major.
  void put_array(const std::string& name, CheckpointType type, std::uint64_t rows, std::uint64_t cols,
                 const void* data);

  /// The whole checkpoint: header, records, checksum.
  std::string bytes() const;

 private:
  void begin_record(const std::string& name, CheckpointType type, std::uint64_t rows, std::uint64_t cols,
                    std::uint64_t payload_bytes);
  std::string kind_;
  std::string body_;
  std::uint64_t count_ = 0;
  std::map<std::string, int> names_;
};

class COLEARN_EXPORT CheckpointReader {
 public:
  /// Parses and verifies `bytes`; `source` (a file path) starts every message. Throws
  /// colearn::Error for a wrong magic, another format version or byte order, a checksum
  /// mismatch (a damaged or cut-short file) or an inconsistent record.
  CheckpointReader(std::string bytes, std::string source);
  /// Reads and verifies the file at `path`.
  static CheckpointReader from_file(const std::string& path);

  const std::string& kind() const { return kind_; }
  const std::string& source() const { return source_; }
  bool has(const std::string& name) const { return records_.count(name) != 0; }
  std::vector<std::string> names() const;

  /// Each getter throws colearn::Error naming the source and the record when the record is
  /// missing (listing those present) or holds another type or shape than expected.
  std::string get_string(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  std::vector<std::int64_t> get_ints(const std::string& name) const;
  double get_real(const std::string& name) const;
  /// Restores an engine written by put_random_engine().
  void get_random_engine(const std::string& name, std::mt19937_64& engine) const;
  /// Rows and columns of a matrix record.
  std::pair<std::uint64_t, std::uint64_t> shape(const std::string& name) const;
  /// Reads a matrix record into `matrix` (a matrix or a writable block), whose size must
  /// equal the record's. A float record is read into a double matrix exactly; a double
  /// record is refused by a float matrix (it would round).
  template <class Derived>
  void get_matrix(const std::string& name, const Eigen::DenseBase<Derived>& matrix) const;
  /// Copies a record of `type` with exactly `rows` x `cols` elements into `data`.
  void get_array(const std::string& name, CheckpointType type, std::uint64_t rows, std::uint64_t cols,
                 void* data) const;
  /// Throws colearn::Error "<source>: <message>".
  [[noreturn]] void fail(const std::string& message) const;

 private:
  struct Record {
    CheckpointType type;
    std::uint64_t rows, cols, offset, size;
  };
  const Record& find(const std::string& name) const;
  std::string bytes_;
  std::string source_;
  std::string kind_;
  std::map<std::string, Record> records_;
  std::vector<std::string> order_;
};

// --- templates --------------------------------------------------------------------------

namespace checkpoint_detail {
template <class Scalar>
constexpr CheckpointType type_of() {
  static_assert(std::is_same<Scalar, float>::value || std::is_same<Scalar, double>::value,
                "checkpoint matrices hold float or double");
  return std::is_same<Scalar, float>::value ? CheckpointType::Float32 : CheckpointType::Float64;
}
}  // namespace checkpoint_detail

template <class Derived>
void CheckpointWriter::put_matrix(const std::string& name, const Eigen::DenseBase<Derived>& matrix) {
  using Scalar = typename Derived::Scalar;
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor> dense = matrix;
  put_array(name, checkpoint_detail::type_of<Scalar>(), static_cast<std::uint64_t>(dense.rows()),
            static_cast<std::uint64_t>(dense.cols()), dense.data());
}

template <class Derived>
void CheckpointReader::get_matrix(const std::string& name, const Eigen::DenseBase<Derived>& matrix) const {
  using Scalar = typename Derived::Scalar;
  Derived& into = const_cast<Derived&>(matrix.derived());
  const auto rows = static_cast<std::uint64_t>(into.rows()), cols = static_cast<std::uint64_t>(into.cols());
  if (std::is_same<Scalar, double>::value && has(name) && find(name).type == CheckpointType::Float32) {
    Eigen::MatrixXf stored(into.rows(), into.cols());
    get_array(name, CheckpointType::Float32, rows, cols, stored.data());
    into = stored.cast<Scalar>();
    return;
  }
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor> stored(into.rows(), into.cols());
  get_array(name, checkpoint_detail::type_of<Scalar>(), rows, cols, stored.data());
  into = stored;
}

}  // namespace colearn
