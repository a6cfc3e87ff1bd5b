// TempDir makes a fresh folder, writes files in it, and removes it all on destruction.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <catch2/catch.hpp>

#include "test_plugins.hpp"

TEST_CASE("TempDir: fresh, writable, removed afterwards", "[support][tempdir]") {
  std::filesystem::path where;
  {
    colearn::test::TempDir a, b;
    where = a.path();
    CHECK(a.path() != b.path());
    CHECK(std::filesystem::is_directory(a.path()));
    CHECK(std::filesystem::is_empty(a.path()));
    const std::string file = a.write("sub/x.bin", std::string("a\0b", 3));
    CHECK(file == (a.path() / "sub/x.bin").string());
    std::ifstream in(file, std::ios::binary);
    const std::string back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(back == std::string("a\0b", 3));
  }
  CHECK_FALSE(std::filesystem::exists(where));
}

TEST_CASE("built_plugin: a missing plugin is an error naming it", "[support][plugins]") {
  CHECK_THROWS_WITH(colearn::test::built_plugin(colearn::PluginKind::Activation, "no_such_activation"),
                    Catch::Contains("no_such_activation"));
}
