#include "analysis_text.hpp"

#include "supercav/analysis.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <variant>

namespace supercav {

using Eigen::MatrixXd;

const char* mode_name(PlaningMode mode) {
  switch (mode) {
    case PlaningMode::free_flight: return "free flight";
    case PlaningMode::bottom_planing: return "bottom planing";
    case PlaningMode::top_planing: return "top planing";
  }
  return "?";
}

const char* mode_key(PlaningMode mode) {
  switch (mode) {
    case PlaningMode::free_flight: return "free";
    case PlaningMode::bottom_planing: return "bottom_planing";
    case PlaningMode::top_planing: return "top_planing";
  }
  return "?";
}

std::string orders_text(const std::vector<std::optional<int>>& orders) {
  std::vector<std::string> parts;
  for (const auto& r : orders) parts.push_back(r ? std::to_string(*r) : "undefined");
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

std::string complex_text(std::complex<double> z) {
  // A double root comes out split by about sqrt(rounding); show it as real then.
  if (std::abs(z.imag()) <= 1e-6 * std::max(1.0, std::abs(z))) return fmt::format("{:.6g}", z.real());
  return fmt::format("{:.6g} {} {:.6g}i", z.real(), z.imag() < 0 ? "-" : "+", std::abs(z.imag()));
}

std::string eigenvalues_text(const std::vector<std::complex<double>>& values) {
  std::vector<std::string> parts;
  for (const auto& z : values) parts.push_back(complex_text(z));
  return fmt::format("{}", fmt::join(parts, ", "));
}

std::string matrix_text(const std::string& name, const MatrixXd& M) {
  const double floor = 1e-12 * (M.size() ? M.cwiseAbs().maxCoeff() : 0.0);
  std::string out = fmt::format("  {} =\n", name);
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    out += "    [";
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      const double v = std::abs(M(i, j)) <= floor ? 0.0 : M(i, j);
      out += fmt::format(" {:>12.6g}", v);
    }
    out += " ]\n";
  }
  return out;
}

namespace {

// A binary leaf: its subtype says what it holds; the bytes are two uint64
// (rows, columns) and then the doubles, row by row (a complex value as re, im).
enum LeafKind : std::uint64_t { real_matrix = 1, complex_column = 2 };

nlohmann::ordered_json leaf(LeafKind kind, std::uint64_t rows, std::uint64_t cols, const double* values,
                            std::size_t count) {
  std::vector<std::uint8_t> bytes(2 * sizeof(std::uint64_t) + count * sizeof(double));
  const std::uint64_t shape[2] = {rows, cols};
  std::memcpy(bytes.data(), shape, sizeof shape);
  if (count > 0) std::memcpy(bytes.data() + sizeof shape, values, count * sizeof(double));
  return nlohmann::ordered_json::binary(std::move(bytes), kind);
}

}  // namespace

nlohmann::ordered_json matrix_json(const MatrixXd& M) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = M;
  return leaf(real_matrix, static_cast<std::uint64_t>(M.rows()), static_cast<std::uint64_t>(M.cols()), rows.data(),
              static_cast<std::size_t>(rows.size()));
}

nlohmann::ordered_json eigenvalues_json(const std::vector<std::complex<double>>& values) {
  // std::complex<double> is laid out as double[2] (re, im).
  return leaf(complex_column, values.size(), 1, reinterpret_cast<const double*>(values.data()), 2 * values.size());
}

AnalysisArray array_of(const nlohmann::ordered_json::binary_t& leaf) {
  std::uint64_t shape[2] = {0, 0};
  if (!leaf.has_subtype() || leaf.size() < sizeof shape) throw std::invalid_argument("array_of: not an analysis leaf");
  std::memcpy(shape, leaf.data(), sizeof shape);
  const std::size_t doubles = (leaf.size() - sizeof shape) / sizeof(double);
  const std::uint8_t* data = leaf.data() + sizeof shape;
  if (leaf.subtype() == real_matrix && doubles == shape[0] * shape[1]) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(shape[0], shape[1]);
    if (doubles > 0) std::memcpy(M.data(), data, doubles * sizeof(double));
    return MatrixXd(M);
  }
  if (leaf.subtype() == complex_column && doubles == 2 * shape[0]) {
    std::vector<std::complex<double>> values(shape[0]);
    if (doubles > 0) std::memcpy(values.data(), data, doubles * sizeof(double));
    return values;
  }
  throw std::invalid_argument("array_of: not an analysis leaf");
}

nlohmann::ordered_json plain_json(const nlohmann::ordered_json& typed) {
  using json = nlohmann::ordered_json;
  if (typed.is_binary()) {
    json out = json::array();
    std::visit(
        [&](const auto& array) {
          if constexpr (std::is_same_v<std::decay_t<decltype(array)>, MatrixXd>) {
            for (Eigen::Index i = 0; i < array.rows(); ++i) {
              json row = json::array();
              for (Eigen::Index j = 0; j < array.cols(); ++j) row.push_back(array(i, j));
              out.push_back(std::move(row));
            }
          } else {
            for (const auto& z : array) out.push_back({z.real(), z.imag()});
          }
        },
        array_of(typed.get_binary()));
    return out;
  }
  if (typed.is_array()) {
    json out = json::array();
    for (const json& item : typed) out.push_back(plain_json(item));
    return out;
  }
  if (typed.is_object()) {
    json out = json::object();
    for (const auto& [key, item] : typed.items()) out[key] = plain_json(item);
    return out;
  }
  return typed;
}

nlohmann::ordered_json orders_json(const std::vector<std::optional<int>>& orders) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& r : orders) out.push_back(r ? nlohmann::ordered_json(*r) : nlohmann::ordered_json(nullptr));
  return out;
}

}  // namespace supercav
