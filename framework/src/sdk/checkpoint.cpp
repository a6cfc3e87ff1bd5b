// Checkpoint files: writer, verifying reader (layout in colearn/checkpoint.hpp).
#include "colearn/checkpoint.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <zlib.h>

#include "colearn/error.hpp"
#include "colearn/learner.hpp"
#include "colearn/plant.hpp"

namespace colearn {

static_assert(std::numeric_limits<float>::is_iec559 && std::numeric_limits<double>::is_iec559,
              "checkpoints store IEEE-754 float and double bits");

namespace {

constexpr char kMagic[8] = {'C', 'O', 'L', 'N', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::uint32_t kByteOrderSwapped = 0x04030201u;
// Bounds that keep a damaged file from asking for absurd sizes before the checksum is read.
constexpr std::uint32_t kMaxNameLength = 4096;

std::uint32_t crc_of(const char* data, std::size_t size) {
  return static_cast<std::uint32_t>(
      crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(data), static_cast<z_size_t>(size)));
}

template <class T>
void append(std::string& out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  out.append(raw, sizeof(T));
}

std::size_t element_size(CheckpointType type) {
  switch (type) {
    case CheckpointType::Bytes: return 1;
    case CheckpointType::Int64: return 8;
    case CheckpointType::Float32: return 4;
    case CheckpointType::Float64: return 8;
  }
  return 0;
}

bool known_type(std::uint8_t code) {
  return code == 1 || code == 2 || code == 4 || code == 5;
}

/// rows * cols * element bytes, or false on overflow.
bool payload_size(std::uint64_t rows, std::uint64_t cols, std::size_t element, std::uint64_t* out) {
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  if (rows != 0 && cols > max / rows) return false;
  const std::uint64_t n = rows * cols;
  if (n != 0 && element > max / n) return false;
  *out = n * element;
  return true;
}

/// Sequential reads from the verified buffer; every read is bounds-checked.
class Cursor {
 public:
  Cursor(const std::string& bytes, std::size_t end, const CheckpointReader& reader)
      : bytes_(bytes), end_(end), reader_(reader) {}
  template <class T>
  T read(const char* what) {
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  std::string read_text(std::uint32_t length, const char* what) {
    need(length, what);
    std::string text = bytes_.substr(at_, length);
    at_ += length;
    return text;
  }
  void skip(std::uint64_t n, const char* what) {
    need(n, what);
    at_ += static_cast<std::size_t>(n);
  }
  std::size_t at() const { return at_; }
  bool done() const { return at_ == end_; }

 private:
  void need(std::uint64_t n, const char* what) {
    if (n > end_ - at_) reader_.fail(fmt::format("the file ends inside {} (offset {})", what, at_));
  }
  const std::string& bytes_;
  std::size_t end_;
  std::size_t at_ = 0;
  const CheckpointReader& reader_;
};

}  // namespace

const char* to_string(CheckpointType type) {
  switch (type) {
    case CheckpointType::Bytes: return "bytes";
    case CheckpointType::Int64: return "int64";
    case CheckpointType::Float32: return "float32";
    case CheckpointType::Float64: return "float64";
  }
  return "unknown";
}

// --- writer -------------------------------------------------------------------------------

CheckpointWriter::CheckpointWriter(std::string kind) : kind_(std::move(kind)) {}

void CheckpointWriter::begin_record(const std::string& name, CheckpointType type, std::uint64_t rows,
                                    std::uint64_t cols, std::uint64_t payload_bytes) {
  if (name.empty() || name.size() > kMaxNameLength)
    throw Error(fmt::format("checkpoint '{}': a record name must have 1 to {} characters", kind_, kMaxNameLength));
  if (!names_.emplace(name, 0).second)
    throw Error(fmt::format("checkpoint '{}': record '{}' written twice", kind_, name));
  append<std::uint32_t>(body_, static_cast<std::uint32_t>(name.size()));
  body_ += name;
  append<std::uint8_t>(body_, static_cast<std::uint8_t>(type));
  append<std::uint64_t>(body_, rows);
  append<std::uint64_t>(body_, cols);
  append<std::uint64_t>(body_, payload_bytes);
  ++count_;
}

void CheckpointWriter::put_string(const std::string& name, const std::string& text) {
  begin_record(name, CheckpointType::Bytes, text.size(), 1, text.size());
  body_ += text;
}

void CheckpointWriter::put_int(const std::string& name, std::int64_t value) {
  put_array(name, CheckpointType::Int64, 1, 1, &value);
}

void CheckpointWriter::put_ints(const std::string& name, const std::vector<std::int64_t>& values) {
  put_array(name, CheckpointType::Int64, values.size(), 1, values.data());
}

void CheckpointWriter::put_real(const std::string& name, double value) {
  put_array(name, CheckpointType::Float64, 1, 1, &value);
}

void CheckpointWriter::put_random_engine(const std::string& name, const std::mt19937_64& engine) {
  std::ostringstream text;
  text << engine;  // the state words and the position, as the standard defines the text form
  put_string(name, text.str());
}

void CheckpointWriter::put_array(const std::string& name, CheckpointType type, std::uint64_t rows,
                                 std::uint64_t cols, const void* data) {
  std::uint64_t size = 0;
  if (!payload_size(rows, cols, element_size(type), &size) || size > body_.max_size() - body_.size())
    throw Error(fmt::format("checkpoint '{}': record '{}' of {} x {} is too large", kind_, name, rows, cols));
  begin_record(name, type, rows, cols, size);
  if (size > 0) body_.append(static_cast<const char*>(data), static_cast<std::size_t>(size));
}

std::string CheckpointWriter::bytes() const {
  std::string out(kMagic, sizeof kMagic);
  append<std::uint32_t>(out, kCheckpointFormatVersion);
  append<std::uint32_t>(out, kByteOrderMark);
  append<std::uint32_t>(out, static_cast<std::uint32_t>(kind_.size()));
  out += kind_;
  append<std::uint64_t>(out, count_);
  out += body_;
  append<std::uint32_t>(out, crc_of(out.data(), out.size()));
  return out;
}

// --- reader -------------------------------------------------------------------------------

void CheckpointReader::fail(const std::string& message) const {
  throw Error(fmt::format("{}: {}", source_, message));
}

CheckpointReader::CheckpointReader(std::string bytes, std::string source)
    : bytes_(std::move(bytes)), source_(std::move(source)) {
  const std::size_t header = sizeof kMagic + 4 + 4;
  if (bytes_.size() < header || std::memcmp(bytes_.data(), kMagic, sizeof kMagic) != 0)
    fail("not a colearn checkpoint (its first bytes are not COLNCKPT)");
  std::uint32_t version = 0, mark = 0;
  std::memcpy(&version, bytes_.data() + 8, 4);
  std::memcpy(&mark, bytes_.data() + 12, 4);
  if (mark == kByteOrderSwapped)
    fail("written on a machine of the other byte order; checkpoints are portable between machines of the same "
         "byte order only");
  if (mark != kByteOrderMark) fail("damaged checkpoint header (unknown byte-order mark)");
  if (version != kCheckpointFormatVersion)
    fail(fmt::format("checkpoint format version {}; this colearn reads version {}", version,
                     kCheckpointFormatVersion));
  if (bytes_.size() < header + 4 + 8 + 4) fail("the file is cut short (no room for its records and checksum)");
  const std::size_t body_end = bytes_.size() - 4;
  std::uint32_t stored_crc = 0;
  std::memcpy(&stored_crc, bytes_.data() + body_end, 4);
  const std::uint32_t crc = crc_of(bytes_.data(), body_end);
  if (crc != stored_crc)
    fail(fmt::format("checksum mismatch (stored {:08x}, computed {:08x}): the file is damaged or was cut short",
                     stored_crc, crc));

  Cursor in(bytes_, body_end, *this);
  in.skip(header, "the header");
  const auto kind_length = in.read<std::uint32_t>("the kind");
  if (kind_length > kMaxNameLength) fail("damaged checkpoint header (kind too long)");
  kind_ = in.read_text(kind_length, "the kind");
  const auto count = in.read<std::uint64_t>("the record count");
  for (std::uint64_t i = 0; i < count; ++i) {
    const auto name_length = in.read<std::uint32_t>("a record name");
    if (name_length == 0 || name_length > kMaxNameLength) fail(fmt::format("record {}: damaged name length", i));
    std::string name = in.read_text(name_length, "a record name");
    const auto code = in.read<std::uint8_t>("a record type");
    if (!known_type(code)) fail(fmt::format("record '{}': unknown type code {}", name, code));
    Record r{static_cast<CheckpointType>(code), 0, 0, 0, 0};
    r.rows = in.read<std::uint64_t>("a record shape");
    r.cols = in.read<std::uint64_t>("a record shape");
    r.size = in.read<std::uint64_t>("a record size");
    std::uint64_t expected = 0;
    if (!payload_size(r.rows, r.cols, element_size(r.type), &expected) || expected != r.size)
      fail(fmt::format("record '{}': {} bytes do not hold {} x {} {}", name, r.size, r.rows, r.cols,
                       to_string(r.type)));
    r.offset = in.at();
    in.skip(r.size, "a record's values");
    if (!records_.emplace(name, r).second) fail(fmt::format("record '{}' appears twice", name));
    order_.push_back(std::move(name));
  }
  if (!in.done()) fail("damaged checkpoint (bytes after the last record)");
}

CheckpointReader CheckpointReader::from_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(fmt::format("{}: cannot open the checkpoint: {}", path, std::strerror(errno)));
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) throw Error(fmt::format("{}: cannot read the checkpoint", path));
  return CheckpointReader(content.str(), path);
}

std::vector<std::string> CheckpointReader::names() const { return order_; }

const CheckpointReader::Record& CheckpointReader::find(const std::string& name) const {
  const auto it = records_.find(name);
  if (it == records_.end()) {
    std::string present;
    for (const std::string& n : order_) present += (present.empty() ? "" : ", ") + n;
    fail(fmt::format("no record '{}' in this {} checkpoint (it has: {})", name, kind_.empty() ? "" : "'" + kind_ + "'",
                     present.empty() ? "none" : present));
  }
  return it->second;
}

void CheckpointReader::get_array(const std::string& name, CheckpointType type, std::uint64_t rows,
                                 std::uint64_t cols, void* data) const {
  const Record& r = find(name);
  if (r.type != type || r.rows != rows || r.cols != cols)
    fail(fmt::format("record '{}' holds {} x {} {}, expected {} x {} {}", name, r.rows, r.cols, to_string(r.type), rows,
                     cols, to_string(type)));
  if (r.size > 0) std::memcpy(data, bytes_.data() + r.offset, static_cast<std::size_t>(r.size));
}

std::pair<std::uint64_t, std::uint64_t> CheckpointReader::shape(const std::string& name) const {
  const Record& r = find(name);
  return {r.rows, r.cols};
}

std::string CheckpointReader::get_string(const std::string& name) const {
  const Record& r = find(name);
  if (r.type != CheckpointType::Bytes) fail(fmt::format("record '{}' holds {}, expected bytes", name, to_string(r.type)));
  return bytes_.substr(static_cast<std::size_t>(r.offset), static_cast<std::size_t>(r.size));
}

std::int64_t CheckpointReader::get_int(const std::string& name) const {
  std::int64_t value = 0;
  get_array(name, CheckpointType::Int64, 1, 1, &value);
  return value;
}

std::vector<std::int64_t> CheckpointReader::get_ints(const std::string& name) const {
  const Record& r = find(name);
  if (r.type != CheckpointType::Int64 || r.cols != 1)
    fail(fmt::format("record '{}' holds {} x {} {}, expected a list of int64", name, r.rows, r.cols, to_string(r.type)));
  std::vector<std::int64_t> values(static_cast<std::size_t>(r.rows));
  get_array(name, CheckpointType::Int64, r.rows, 1, values.data());
  return values;
}

void CheckpointReader::get_random_engine(const std::string& name, std::mt19937_64& engine) const {
  std::istringstream text(get_string(name));
  std::mt19937_64 restored;
  text >> restored;
  if (text.fail()) fail(fmt::format("record '{}' is not the state of a mt19937_64 engine", name));
  engine = restored;
}

double CheckpointReader::get_real(const std::string& name) const {
  double value = 0;
  get_array(name, CheckpointType::Float64, 1, 1, &value);
  return value;
}

// --- the Learner defaults ------------------------------------------------------------------

void Learner::save_state(CheckpointWriter& /*out*/) const {
  throw Error("this learner cannot save its state (it does not implement save_state; has_state() is false)");
}

void Learner::load_state(const CheckpointReader& in, StateScope /*scope*/) {
  in.fail("this learner cannot load a saved state (it does not implement load_state; has_state() is false)");
}

// --- the Plant defaults --------------------------------------------------------------------

void Plant::save_state(CheckpointWriter& /*out*/) const {
  throw Error("this plant cannot save its state (it does not implement save_state; has_state() is false)");
}

void Plant::load_state(const CheckpointReader& in) {
  in.fail("this plant cannot load a saved state (it does not implement load_state; has_state() is false)");
}

}  // namespace colearn
