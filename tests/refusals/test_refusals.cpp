// Every bad file of bad/ is refused by `colearn validate` and by `colearn run` alike: exit
// 2, the same message (the one the file's "refused with:" line names), and run writes
// nothing. A check that only `run` makes (after it has made a run folder) fails here.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "cli_process.hpp"
#include "synthetic_idx.hpp"
#include "test_plugins.hpp"

namespace fs = std::filesystem;

namespace {

/// The text after "# refused with: " in the file's header.
std::string expected_message(const fs::path& file) {
  std::ifstream in(file);
  const std::string tag = "# refused with: ";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(tag, 0) == 0) return line.substr(tag.size());
  return "";
}

std::vector<fs::path> bad_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(COLEARN_REFUSALS_DIR))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

bool is_empty_or_missing(const fs::path& folder) {
  std::error_code ec;
  return !fs::exists(folder, ec) || fs::is_empty(folder, ec);
}

}  // namespace

TEST_CASE("refusals: validate and run refuse every bad file alike, and run writes nothing", "[cli][refusals]") {
  colearn::test::TempDir tmp;
  colearn::test::write_synthetic_mnist(fs::path(tmp.path()) / "data" / "mnist", 60, 20);
  const colearn::test::CliOptions options{tmp.path(), {{"COLEARN_DATA_DIR", tmp.file("data")}}};
  const std::vector<fs::path> files = bad_files();
  REQUIRE(files.size() >= 10);
  for (const fs::path& source : files) {
    const std::string name = source.filename().string();
    DYNAMIC_SECTION(name) {
      const std::string expected = expected_message(source);
      REQUIRE_FALSE(expected.empty());
      const std::string file = tmp.file(name);
      fs::copy_file(source, file, fs::copy_options::overwrite_existing);
      const colearn::test::CliRun validate = colearn::test::run_colearn({"validate", file}, options);
      INFO("validate: " << validate.err);
      CHECK(validate.exit_code == 2);
      CHECK_THAT(validate.err, Catch::Contains(expected));

      const std::string runs = tmp.file("runs-" + source.stem().string());
      const colearn::test::CliRun run = colearn::test::run_colearn({"run", file, "--quiet", "--out", runs}, options);
      INFO("run: " << run.err);
      CHECK(run.exit_code == 2);
      CHECK(run.err == validate.err);
      CHECK(is_empty_or_missing(runs));
    }
  }
}
