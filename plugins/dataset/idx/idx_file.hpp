// Reading one IDX file (the MNIST format), plain or gzip-compressed, with every check a
// user can trip over reported as colearn::Error naming the file.
//
// IDX layout (big-endian): 2 zero bytes, a data-type byte (0x08 = unsigned byte), the
// number of dimensions, one uint32 per dimension, then the items row-major.
// Images are 0x00000803 (count x rows x cols), labels 0x00000801 (count).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace colearn::idx {

/// What kind of IDX file is expected: fixes the magic number and the number of dimensions.
enum class IdxKind { Images, Labels };

struct IdxContents {
  std::string path;
  bool gzip = false;
  std::uint32_t count = 0;       // items the header declares
  std::uint32_t rows = 1, cols = 1;  // images only
  std::size_t loaded = 0;        // items actually read (<= count; the first ones)
  std::vector<std::uint8_t> bytes;  // loaded * rows * cols bytes, row-major per item
};

/// Reads `path`, detecting gzip by its magic bytes (1f 8b), not by the name. `limit` > 0
/// reads only the first `limit` items. Without a limit the whole file is read and its size
/// must match the header exactly; with one, a plain file's size is still checked against
/// the header, a gzip stream is only decompressed as far as needed (its tail is unchecked).
/// `missing_hint` is appended to the error for a missing file ("run scripts/fetch-data.sh").
IdxContents read_idx(const std::string& path, IdxKind kind, std::size_t limit, const std::string& missing_hint);

}  // namespace colearn::idx
