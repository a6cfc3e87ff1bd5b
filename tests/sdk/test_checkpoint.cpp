// The checkpoint format (colearn/checkpoint.hpp): exact round trips of float and double
// bits, and a clear refusal of every kind of damage, another version or byte order, and
// records of another type or shape.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "colearn/checkpoint.hpp"
#include "colearn/error.hpp"

using Catch::Matchers::Contains;
using colearn::CheckpointReader;
using colearn::CheckpointWriter;

namespace {

template <class T>
std::uint64_t bits(T value) {
  std::uint64_t out = 0;
  std::memcpy(&out, &value, sizeof(T));
  return out;
}

/// Values whose bits a text round trip or a careless conversion would lose.
template <class T>
std::vector<T> awkward_values() {
  using L = std::numeric_limits<T>;
  T nan_payload;
  const std::uint64_t pattern = sizeof(T) == 4 ? 0x7fc12345u : 0x7ff8000000abcdefull;
  std::memcpy(&nan_payload, &pattern, sizeof(T));
  return {T(0), -T(0), L::denorm_min(), -L::denorm_min(), L::min(), L::max(), L::lowest(), L::infinity(),
          -L::infinity(), L::epsilon(), T(1) / T(3), nan_payload};
}

CheckpointWriter sample_writer() {
  CheckpointWriter out("test state");
  out.put_string("learner", "example");
  out.put_int("epoch", -7);
  out.put_ints("order", {3, 1, 2, std::numeric_limits<std::int64_t>::max()});
  out.put_real("time", 0.1);
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  out.put_matrix("W", m);
  return out;
}

}  // namespace

TEST_CASE("checkpoint records read back bit for bit") {
  SECTION("float and double matrices, including NaN payloads, -0, subnormals and infinities") {
    const auto floats = awkward_values<float>();
    const auto doubles = awkward_values<double>();
    Eigen::MatrixXf f(2, 6);
    Eigen::MatrixXd d(3, 4);
    for (Eigen::Index i = 0; i < f.size(); ++i) f.data()[i] = floats[static_cast<std::size_t>(i)];
    for (Eigen::Index i = 0; i < d.size(); ++i) d.data()[i] = doubles[static_cast<std::size_t>(i)];
    CheckpointWriter out("test");
    out.put_matrix("f", f);
    out.put_matrix("d", d);
    out.put_real("nan", doubles.back());
    const CheckpointReader in(out.bytes(), "mem");
    Eigen::MatrixXf f2(2, 6);
    Eigen::MatrixXd d2(3, 4);
    in.get_matrix("f", f2);
    in.get_matrix("d", d2);
    for (Eigen::Index i = 0; i < f.size(); ++i) CHECK(bits(f2.data()[i]) == bits(f.data()[i]));
    for (Eigen::Index i = 0; i < d.size(); ++i) CHECK(bits(d2.data()[i]) == bits(d.data()[i]));
    CHECK(bits(in.get_real("nan")) == bits(doubles.back()));
    CHECK(in.kind() == "test");
    CHECK(in.names() == std::vector<std::string>{"f", "d", "nan"});
  }
  SECTION("strings, integers and lists keep their values") {
    const CheckpointReader in(sample_writer().bytes(), "mem");
    CHECK(in.get_string("learner") == "example");
    CHECK(in.get_int("epoch") == -7);
    CHECK(in.get_ints("order") == std::vector<std::int64_t>{3, 1, 2, std::numeric_limits<std::int64_t>::max()});
    CHECK(in.get_real("time") == 0.1);
    CHECK(in.shape("W") == std::make_pair<std::uint64_t, std::uint64_t>(2, 3));
  }
  SECTION("a block of a padded, row-major matrix is stored by its logical elements") {
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> padded(8, 3);
    padded.setConstant(99.0f);
    padded.topRows(5) << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15;
    CheckpointWriter out("test");
    out.put_matrix("W", padded.topRows(5));
    const CheckpointReader in(out.bytes(), "mem");
    CHECK(in.shape("W") == std::make_pair<std::uint64_t, std::uint64_t>(5, 3));
    Eigen::MatrixXf plain(5, 3);
    in.get_matrix("W", plain);
    CHECK(plain == padded.topRows(5));
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> into(8, 3);
    into.setZero();
    in.get_matrix("W", into.topRows(5));
    CHECK(into.topRows(5) == padded.topRows(5));
    CHECK(into.bottomRows(3).isZero());
  }
  SECTION("a float record widens exactly into a double matrix; a double one is refused by a float matrix") {
    Eigen::MatrixXf f = Eigen::MatrixXf::Constant(2, 2, 1.0f / 3.0f);
    Eigen::MatrixXd d = Eigen::MatrixXd::Constant(2, 2, 1.0 / 3.0);
    CheckpointWriter out("test");
    out.put_matrix("f", f);
    out.put_matrix("d", d);
    const CheckpointReader in(out.bytes(), "mem");
    Eigen::MatrixXd wide(2, 2);
    in.get_matrix("f", wide);
    CHECK(wide == f.cast<double>());
    Eigen::MatrixXf narrow(2, 2);
    CHECK_THROWS_WITH(in.get_matrix("d", narrow),
                      Contains("mem: record 'd' holds 2 x 2 float64, expected 2 x 2 float32"));
  }
}

TEST_CASE("a checkpoint refuses what it cannot read, naming the source") {
  const std::string good = sample_writer().bytes();
  SECTION("a record of another shape or type, or a missing one") {
    const CheckpointReader in(good, "run/model.ckpt");
    Eigen::MatrixXd wrong(3, 2);
    CHECK_THROWS_WITH(in.get_matrix("W", wrong),
                      Contains("run/model.ckpt: record 'W' holds 2 x 3 float64, expected 3 x 2 float64"));
    CHECK_THROWS_WITH(in.get_int("learner"), Contains("record 'learner' holds 7 x 1 bytes, expected 1 x 1 int64"));
    CHECK_THROWS_WITH(in.get_string("V"), Contains("no record 'V'") && Contains("learner, epoch, order, time, W"));
  }
  SECTION("any flipped byte fails the checksum (or the header checks before it)") {
    for (std::size_t at = 0; at < good.size(); ++at) {
      std::string damaged = good;
      damaged[at] = static_cast<char>(damaged[at] ^ 0x10);
      CHECK_THROWS_AS(CheckpointReader(damaged, "x"), colearn::Error);
    }
    std::string damaged = good;
    damaged[good.size() / 2] ^= 1;
    CHECK_THROWS_WITH(CheckpointReader(damaged, "x.ckpt"),
                      Contains("x.ckpt: checksum mismatch") && Contains("damaged or was cut short"));
  }
  SECTION("a file cut short at any length") {
    for (std::size_t length = 0; length < good.size(); ++length)
      CHECK_THROWS_AS(CheckpointReader(good.substr(0, length), "x"), colearn::Error);
    CHECK_THROWS_WITH(CheckpointReader(good.substr(0, 4), "x"), Contains("not a colearn checkpoint"));
  }
  SECTION("another format version or byte order") {
    std::string other = good;
    const std::uint32_t version = colearn::kCheckpointFormatVersion + 1;
    std::memcpy(&other[8], &version, 4);
    CHECK_THROWS_WITH(CheckpointReader(other, "x"),
                      Contains("checkpoint format version " + std::to_string(version)) &&
                          Contains("reads version " + std::to_string(colearn::kCheckpointFormatVersion)));
    std::string swapped = good;
    const std::uint32_t mark = 0x04030201u;
    std::memcpy(&swapped[12], &mark, 4);
    CHECK_THROWS_WITH(CheckpointReader(swapped, "x"), Contains("other byte order"));
  }
  SECTION("a text file") {
    CHECK_THROWS_WITH(CheckpointReader("format colearn-sgd-weights 1\n", "weights.txt"),
                      Contains("weights.txt: not a colearn checkpoint"));
  }
  SECTION("a missing file") {
    CHECK_THROWS_WITH(CheckpointReader::from_file("/nonexistent/model.ckpt"),
                      Contains("/nonexistent/model.ckpt: cannot open the checkpoint"));
  }
}

TEST_CASE("a writer refuses a record name twice") {
  CheckpointWriter out("test");
  out.put_int("a", 1);
  CHECK_THROWS_WITH(out.put_int("a", 2), Contains("record 'a' written twice"));
  CHECK_THROWS_WITH(out.put_int("", 2), Contains("record name"));
}

TEST_CASE("a random engine's state continues the same stream", "[checkpoint]") {
  std::mt19937_64 engine(42);
  for (int i = 0; i < 1000; ++i) engine();
  CheckpointWriter out("test");
  out.put_random_engine("rng", engine);
  const CheckpointReader in(out.bytes(), "mem");
  std::mt19937_64 restored(7);
  in.get_random_engine("rng", restored);
  for (int i = 0; i < 100; ++i) REQUIRE(restored() == engine());
  CheckpointWriter bad("test");
  bad.put_string("rng", "not a state");
  std::mt19937_64 other;
  CHECK_THROWS_WITH(CheckpointReader(bad.bytes(), "x").get_random_engine("rng", other),
                    Contains("x: record 'rng' is not the state of a mt19937_64 engine"));
}
