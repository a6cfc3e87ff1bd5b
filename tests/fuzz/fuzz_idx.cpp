// Fuzz target: the IDX reader (plugins/dataset/idx/idx_file.cpp), plain and gzip.
// The input's first byte picks how the rest reaches the reader: as it is (plain, or a
// gzip stream if it starts with 1f 8b), or gzip-compressed here first, so that mutations
// of a header also reach the reader through the gzip path. Each file is read as images
// and as labels, whole and with a limit. Expected: contents that match the header, or a
// colearn::Error.
#include <cstddef>
#include <cstdint>
#include <string>

#include <zlib.h>

#include "colearn/error.hpp"
#include "fuzz_support.hpp"
#include "idx_file.hpp"

namespace {

std::string gzip(const std::uint8_t* data, std::size_t size) {
  z_stream stream{};
  if (deflateInit2(&stream, Z_BEST_SPEED, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) __builtin_trap();
  std::string out(deflateBound(&stream, size) + 32, '\0');
  stream.next_in = const_cast<Bytef*>(data);
  stream.avail_in = static_cast<uInt>(size);
  stream.next_out = reinterpret_cast<Bytef*>(out.data());
  stream.avail_out = static_cast<uInt>(out.size());
  if (deflate(&stream, Z_FINISH) != Z_STREAM_END) __builtin_trap();
  out.resize(stream.total_out);
  deflateEnd(&stream);
  return out;
}

void check(const colearn::idx::IdxContents& c) {
  // What the reader promises: the bytes of the items it says it loaded, no more.
  const std::size_t item = static_cast<std::size_t>(c.rows) * c.cols;
  if (c.loaded > c.count || c.bytes.size() != c.loaded * item) __builtin_trap();
}

void read_all_ways(const std::string& path) {
  using colearn::idx::IdxKind;
  for (IdxKind kind : {IdxKind::Images, IdxKind::Labels})
    for (std::size_t limit : {std::size_t{0}, std::size_t{3}}) {
      try {
        check(colearn::idx::read_idx(path, kind, limit, ""));
      } catch (const colearn::Error&) {
      }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const std::string path = (colearn::fuzz::scratch_dir("idx") / "input.idx").string();
  const bool compress_here = data[0] & 1;
  if (compress_here) colearn::fuzz::write_file(path, gzip(data + 1, size - 1));
  else colearn::fuzz::write_file(path, data + 1, size - 1);
  read_all_ways(path);
  return 0;
}
