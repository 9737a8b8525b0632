#include "analysis_text.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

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

nlohmann::ordered_json matrix_json(const MatrixXd& M) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::ordered_json eigenvalues_json(const std::vector<std::complex<double>>& values) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& z : values) out.push_back({z.real(), z.imag()});
  return out;
}

nlohmann::ordered_json orders_json(const std::vector<std::optional<int>>& orders) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& r : orders) out.push_back(r ? nlohmann::ordered_json(*r) : nlohmann::ordered_json(nullptr));
  return out;
}

}  // namespace supercav
