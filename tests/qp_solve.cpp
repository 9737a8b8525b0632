// Solves recorded QPs (qp_problem_json format) and prints one JSON line per file
// {"file", "status", "x", "objective", "iterations"}: the C++ side of the
// comparison with cvxopt in qp_cvxopt_check.py.
#include "supercav/qp.hpp"

#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::ifstream in(argv[i]);
    if (!in) {
      std::cerr << argv[i] << ": cannot be read\n";
      return 2;
    }
    const supercav::QpProblem problem = supercav::qp_problem_from_json(nlohmann::json::parse(in));
    supercav::QpSolver solver(static_cast<int>(problem.f.size()), static_cast<int>(problem.G.rows()));
    const supercav::QpSolution& s = solver.solve(problem);
    nlohmann::json x = nlohmann::json::array();
    for (double v : s.x) x.push_back(v);
    std::cout << nlohmann::json{{"file", argv[i]}, {"status", supercav::to_string(s.status)}, {"x", x},
                                {"objective", s.objective}, {"iterations", s.iterations}}
                     .dump()
              << '\n';
  }
  return 0;
}
