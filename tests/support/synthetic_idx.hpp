// Test helper: small MNIST-format IDX files with a learnable structure, written under the
// standard MNIST names so that `preset: mnist` finds them when COLEARN_DATA_DIR points at
// their parent. Tests use them in place of the real 60k/10k download.
//
//     colearn::test::write_synthetic_mnist(tmp.path() / "data" / "mnist", 600, 200);
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "colearn/error.hpp"

namespace colearn::test {

namespace detail {
inline void put_be32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFF);
}
inline void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw Error("write_synthetic_mnist: cannot write " + path.string());
}
}  // namespace detail

/// One split: `n` images of side x side bytes, 10 classes. Class c lights the pixels whose
/// index p has (3p + 7c) mod 10 < 3, plus deterministic noise; about 60 % of the pixels
/// are exactly zero (as in MNIST, which exercises the learners' zero-input skipping).
inline void write_synthetic_split(const std::filesystem::path& images, const std::filesystem::path& labels,
                                  std::uint32_t n, std::uint32_t side, std::uint32_t salt) {
  std::string img, lab;
  detail::put_be32(img, 0x00000803);
  detail::put_be32(img, n);
  detail::put_be32(img, side);
  detail::put_be32(img, side);
  detail::put_be32(lab, 0x00000801);
  detail::put_be32(lab, n);
  std::uint32_t state = 2463534242u + salt;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t label = (i * 7 + salt) % 10;
    lab += static_cast<char>(label);
    for (std::uint32_t p = 0; p < side * side; ++p) {
      state ^= state << 13;
      state ^= state >> 17;
      state ^= state << 5;
      const std::uint32_t noise = state % 256;
      const bool lit = (3 * p + 7 * label) % 10 < 3;
      int value = 0;
      if (lit) value = 120 + static_cast<int>(noise % 136);   // mostly bright
      else if (noise < 40) value = static_cast<int>(noise * 3);  // sparse dim noise
      if (lit && noise < 25) value = 0;                          // dropped strokes
      img += static_cast<char>(value);
    }
  }
  detail::write_bytes(images, img);
  detail::write_bytes(labels, lab);
}

/// The four MNIST files (train-images-idx3-ubyte, ..., t10k-labels-idx1-ubyte) in `dir`.
inline void write_synthetic_mnist(const std::filesystem::path& dir, std::uint32_t train, std::uint32_t test,
                                  std::uint32_t side = 8) {
  std::filesystem::create_directories(dir);
  write_synthetic_split(dir / "train-images-idx3-ubyte", dir / "train-labels-idx1-ubyte", train, side, 0);
  write_synthetic_split(dir / "t10k-images-idx3-ubyte", dir / "t10k-labels-idx1-ubyte", test, side, 1);
}

}  // namespace colearn::test
