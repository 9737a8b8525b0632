#pragma once
// Text and JSON pieces shared by the analysis report, its claims and the loop
// analysis: one spelling of a matrix, an eigenvalue list or a flight mode.

#include "supercav/planing.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace supercav {

/// "free flight", "bottom planing" or "top planing".
const char* mode_name(PlaningMode mode);
/// "free", "bottom_planing" or "top_planing" (JSON keys, claim ids).
const char* mode_key(PlaningMode mode);
/// "[2, 2]", with "undefined" for a missing order.
std::string orders_text(const std::vector<std::optional<int>>& orders);
/// "a", "a + bi" or "a - bi" to 6 digits; an imaginary part below 1e-6 |z| is dropped.
std::string complex_text(std::complex<double> z);
/// complex_text of each value, comma separated.
std::string eigenvalues_text(const std::vector<std::complex<double>>& values);
/// "  name =" and one bracketed line per row; entries below 1e-12 max|M| print as 0.
std::string matrix_text(const std::string& name, const Eigen::MatrixXd& M);
/// A matrix as one binary leaf of the typed analysis tree (array_of reads it back).
nlohmann::ordered_json matrix_json(const Eigen::MatrixXd& M);
/// Eigenvalues as one binary leaf of the typed analysis tree.
nlohmann::ordered_json eigenvalues_json(const std::vector<std::complex<double>>& values);
/// Orders as numbers, null for a missing one.
nlohmann::ordered_json orders_json(const std::vector<std::optional<int>>& orders);

}  // namespace supercav
