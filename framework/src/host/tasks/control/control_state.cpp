#include "host/tasks/control/control_state.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "colearn/error.hpp"

namespace colearn::host::control {

void save_plant(CheckpointWriter& out, const Plant& plant) {
  CheckpointWriter state("plant");
  plant.save_state(state);
  out.put_string("control.plant", state.bytes());
}

void load_plant(const CheckpointReader& in, Plant& plant) {
  plant.load_state(CheckpointReader(in.get_string("control.plant"), in.source() + " (plant state)"));
}

void save_controller(CheckpointWriter& out, const Controller& controller) {
  CheckpointWriter state("controller");
  controller.save_state(state);
  out.put_string("control.controller", state.bytes());
}

void load_controller(const CheckpointReader& in, Controller& controller) {
  controller.load_state(CheckpointReader(in.get_string("control.controller"), in.source() + " (controller state)"));
}

void save_rows(CheckpointWriter& out, const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& table,
               Eigen::Index rows) {
  out.put_matrix(name, table.topRows(rows));
}

Eigen::Index load_rows(const CheckpointReader& in, const std::string& name, Eigen::MatrixXd& table) {
  const auto [rows, cols] = in.shape(name);
  if (cols != static_cast<std::uint64_t>(table.cols()) || rows > static_cast<std::uint64_t>(table.rows()))
    in.fail(fmt::format("record '{}' holds {} x {} values; this run's table is {} x {}", name, rows, cols,
                        table.rows(), table.cols()));
  const auto n = static_cast<Eigen::Index>(rows);
  in.get_matrix(name, table.topRows(n));
  return n;
}

Eigen::MatrixXd read_csv_table(const std::string& path, const std::vector<std::string>& columns) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(fmt::format("{}: cannot read it ({})", path, std::strerror(errno)));
  std::string header, expected;
  for (std::size_t c = 0; c < columns.size(); ++c) expected += (c ? "," : "") + columns[c];
  std::getline(file, header);
  if (header != expected)
    throw Error(fmt::format("{}:1: expected the header '{}', got '{}'", path, expected, header));
  std::vector<double> values;
  std::string line;
  std::size_t rows = 0;
  for (std::size_t number = 2; std::getline(file, line); ++number) {
    if (line.empty()) continue;
    const char* at = line.c_str();
    for (std::size_t c = 0; c < columns.size(); ++c) {
      char* end = nullptr;
      const double v = std::strtod(at, &end);
      const char expected_end = c + 1 < columns.size() ? ',' : '\0';
      if (end == at || *end != expected_end)
        throw Error(fmt::format("{}:{}: expected {} numbers separated by commas", path, number, columns.size()));
      values.push_back(v);
      at = end + (expected_end ? 1 : 0);
    }
    ++rows;
  }
  Eigen::MatrixXd table(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < columns.size(); ++c)
      table(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = values[r * columns.size() + c];
  return table;
}

}  // namespace colearn::host::control
