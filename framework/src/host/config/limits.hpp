// Input limits of the configuration system: colearn refuses a configuration beyond these
// before it spends unbounded time or memory on it, with an error naming the file or key.
// Every limit here is listed in docs/limits.md; change both together.
#pragma once

#include <cstddef>
#include <string>

namespace colearn::host::config::limits {

/// Bytes of one YAML file (an experiment, a defaults file, a report reference) or of one
/// command-line value. Real experiment files are a few kilobytes.
inline constexpr std::size_t kMaxYamlBytes = std::size_t{1} << 20;
/// Nesting of maps and lists in one YAML document (an experiment needs about 5).
inline constexpr std::size_t kMaxYamlDepth = 64;
/// Values (scalars, lists, maps, with aliases expanded) in one YAML document, and in all
/// the files of one composition together.
inline constexpr std::size_t kMaxYamlValues = 100000;
/// Parts of a dotted key: an override `a.b.c=1` or a sweep.grid key.
inline constexpr std::size_t kMaxKeyParts = 64;
/// Command-line overrides of one command.
inline constexpr std::size_t kMaxOverrides = 10000;
/// Files nested inside each other through `defaults:` (a includes b includes c ...).
inline constexpr std::size_t kMaxIncludeDepth = 32;
/// Files read by one composition, counting a file included twice twice.
inline constexpr std::size_t kMaxComposedFiles = 256;
/// Keys of sweep.grid.
inline constexpr std::size_t kMaxSweepAxes = 32;
/// Points of one sweep (grid cells times seeds).
inline constexpr std::size_t kMaxSweepPoints = 10000;

/// Text quoted in an error message: at most `max` characters, else its start and its
/// length ("aaaa... (90000 characters)"), so a huge input gives a readable message.
/// Control bytes are shown as \xNN, so that a message never carries them to the terminal.
inline std::string excerpt(const std::string& text, std::size_t max = 60) {
  std::string shown;
  for (std::size_t i = 0; i < text.size() && i < max; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7F) {
      static const char* const kHex = "0123456789ABCDEF";
      shown += {'\\', 'x', kHex[c >> 4], kHex[c & 15]};
    } else {
      shown += static_cast<char>(c);
    }
  }
  if (text.size() <= max) return shown;
  return shown + "... (" + std::to_string(text.size()) + " characters)";
}

}  // namespace colearn::host::config::limits
