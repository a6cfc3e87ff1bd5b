// The code blocks of a Markdown file, with the docs-test directives written before them,
// for tests/docs/test_docs.cpp (docs/README of tests/docs: what each directive means).
//
//     <!-- docs-test: skip scripts/install-deps.sh: installs Debian packages (root, network) -->
//     ```sh
//     scripts/install-deps.sh
//     ```
#pragma once

#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace colearn::test {

struct DocBlock {
  std::string file;    // as given
  int line = 0;        // 1-based line of the first line of code
  std::string lang;    // fence info ("sh", "yaml", "console", "cpp", ...); "" unlabelled
  bool indented = false;  // an indented (4 spaces) block rather than a fenced one
  std::vector<std::string> lines;
  std::vector<std::string> directives;  // the text of each <!-- docs-test: ... --> before it
};

namespace detail {
inline std::string trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.pop_back();
  std::size_t start = 0;
  while (start < s.size() && (s[start] == ' ' || s[start] == '\t')) ++start;
  return s.substr(start);
}
inline bool starts_with(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }
}  // namespace detail

/// Fenced blocks (``` with an optional language, indented up to the fence's indentation)
/// and indented blocks (4 spaces after a blank line). Directives are the
/// `<!-- docs-test: ... -->` comments directly before a block (blank lines between allowed).
inline std::vector<DocBlock> read_doc_blocks(const std::string& path, const std::string& shown_name) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::vector<DocBlock> blocks;
  std::vector<std::string> pending;
  bool previous_blank = true;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    const std::string text = detail::trim(line);
    if (detail::starts_with(text, "<!-- docs-test:")) {
      const std::size_t end = text.rfind("-->");
      pending.push_back(detail::trim(text.substr(15, end == std::string::npos ? std::string::npos : end - 15)));
      previous_blank = true;
      continue;
    }
    if (detail::starts_with(text, "```")) {
      DocBlock block;
      block.file = shown_name;
      block.line = static_cast<int>(i) + 2;
      block.lang = detail::trim(text.substr(3));
      block.directives = pending;
      pending.clear();
      const std::size_t indent = line.find('`');
      for (++i; i < lines.size() && !detail::starts_with(detail::trim(lines[i]), "```"); ++i) {
        const std::string& code = lines[i];
        std::size_t cut = 0;
        while (cut < indent && cut < code.size() && code[cut] == ' ') ++cut;
        block.lines.push_back(code.substr(cut));
      }
      blocks.push_back(std::move(block));
      previous_blank = false;
      continue;
    }
    if (previous_blank && detail::starts_with(line, "    ") && !text.empty()) {
      DocBlock block;
      block.file = shown_name;
      block.line = static_cast<int>(i) + 1;
      block.indented = true;
      block.directives = pending;
      pending.clear();
      for (; i < lines.size() && (detail::starts_with(lines[i], "    ") || detail::trim(lines[i]).empty()); ++i)
        block.lines.push_back(lines[i].size() >= 4 ? lines[i].substr(4) : "");
      while (!block.lines.empty() && detail::trim(block.lines.back()).empty()) block.lines.pop_back();
      blocks.push_back(std::move(block));
      --i;
      previous_blank = true;
      continue;
    }
    if (!text.empty()) pending.clear();  // a directive belongs to the block right after it
    previous_blank = text.empty();
  }
  return blocks;
}

}  // namespace colearn::test
