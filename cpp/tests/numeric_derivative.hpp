// cpp/tests/numeric_derivative.hpp — numeric Jacobians that need no step
// tuned by hand, with an error estimate, for checking analytic ones.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "test_support.hpp"

namespace conica_test {

/// Two estimates that agree to this (relative) are taken as converged: a
/// hundredth of the 1e-6 the Jacobian tests ask for.
inline constexpr double kConfident = 1e-8;

/// The rounding of a function value, in ulp of its size: a central difference
/// with step h cannot be trusted below kRoundingUlps eps |f| / h.
inline constexpr double kRoundingUlps = 64;

/// A derivative estimate of a vector function along one coordinate.
struct Derivative {
  Eigen::VectorXd value;
  double error = kNaN;       // NaN when no estimate could be made
  double first_step = kNaN;  // the largest step whose stencil was valid
};

/// Richardson extrapolation of central differences (C. J. F. Ridders,
/// "Accurate computation of F'(x) and F'(x) F''(x)", Advances in Engineering
/// Software 4(2), 1982): central differences of f along coordinate j with
/// steps h0, h0 / c, h0 / c^2, ... fill a tableau whose columns cancel the
/// h^2, h^4, ... error terms; the entry that changes least from its
/// neighbours is the result and that change its error estimate (never below
/// `rounding` / h, the rounding of the difference). It stops once higher
/// orders get worse or the estimate has reached that floor. Steps whose stencil leaves the valid region
/// (f returns NaN) are skipped until the first usable one.
template <typename F>
Derivative ridders_tableau(F&& f, const Eigen::VectorXd& x, int j, double h0, double rounding) {
  constexpr double kShrink = 1.4, kShrink2 = kShrink * kShrink;
  constexpr double kSkip = 4;  // shrink factor while the stencil is still invalid
  constexpr int kTableau = 10, kMaxSkips = 40;
  auto central = [&](double h) {
    Eigen::VectorXd plus = x, minus = x;
    plus[j] += h;
    minus[j] -= h;
    return Eigen::VectorXd((Eigen::VectorXd(f(plus)) - Eigen::VectorXd(f(minus))) / (2 * h));
  };
  std::vector<std::vector<Eigen::VectorXd>> tableau;  // [step][extrapolation order]
  Derivative best;
  double best_error = std::numeric_limits<double>::infinity();  // best.error, before there is one
  double h = h0;
  for (int skips = 0; static_cast<int>(tableau.size()) < kTableau; h /= tableau.empty() ? kSkip : kShrink) {
    const Eigen::VectorXd d = central(h);
    if (d.hasNaN()) {
      if (tableau.empty() && ++skips < kMaxSkips) continue;
      break;
    }
    const std::size_t i = tableau.size();
    if (i == 0) best.first_step = h;
    tableau.push_back({d});
    double factor = kShrink2;
    for (std::size_t k = 1; k <= i; ++k, factor *= kShrink2) {
      tableau[i].push_back((factor * tableau[i][k - 1] - tableau[i - 1][k - 1]) / (factor - 1));
      const double error = std::max({(tableau[i][k] - tableau[i][k - 1]).cwiseAbs().maxCoeff(),
                                     (tableau[i][k] - tableau[i - 1][k - 1]).cwiseAbs().maxCoeff(), rounding / h});
      if (error <= best_error) {
        best_error = error;
        best.value = tableau[i][k];
        best.error = error;
      }
    }
    if (i > 0 && (tableau[i][i] - tableau[i - 1][i - 1]).cwiseAbs().maxCoeff() >= 2 * best_error) break;
    if (best_error <= rounding / h) break;  // smaller steps only round worse
  }
  return best;
}

/// ridders_tableau from first steps h0, h0 / 10, h0 / 100, ... (a tableau
/// only converges once its steps resolve the function's curvature). A single
/// tableau can agree with itself by chance, so the result is the one of two
/// neighbouring decades that agree best, and its error the larger of their
/// own estimates and their disagreement. Stops at the first pair that agrees
/// to kConfident, or once the steps have become so small that rounding makes
/// the estimates far worse than the best.
template <typename F>
Derivative ridders_derivative(F&& f, const Eigen::VectorXd& x, int j, double h0) {
  constexpr int kDecades = 8;
  constexpr double kPastBest = 1e3;  // steps this much worse than the best: rounding has taken over
  const double rounding = kRoundingUlps * kEps * Eigen::VectorXd(f(x)).cwiseAbs().maxCoeff();
  Derivative best, previous = ridders_tableau(f, x, j, h0, rounding);
  for (int k = 1; k < kDecades; ++k) {
    // A decade starts below the previous one's first valid step (the skipped
    // steps would be skipped again).
    if (previous.first_step < h0) h0 = previous.first_step;
    h0 /= 10;
    const Derivative next = ridders_tableau(f, x, j, h0, rounding);
    if (!std::isnan(previous.error) && !std::isnan(next.error)) {
      const double error = std::max({previous.error, next.error, (previous.value - next.value).cwiseAbs().maxCoeff()});
      if (!(error >= best.error)) best = {next.value, error, next.first_step};
      if (best.error <= kConfident * best.value.cwiseAbs().maxCoeff() || error > kPastBest * best.error) break;
    }
    previous = next;
  }
  return best;
}

/// The Jacobian of f at x, column j from ridders_derivative with first step
/// h0[j]; `error[j]` is the column's error estimate.
template <typename F>
Eigen::MatrixXd ridders_jacobian(F&& f, const Eigen::VectorXd& x, const Eigen::VectorXd& h0, Eigen::VectorXd& error) {
  const int rows = static_cast<int>(Eigen::VectorXd(f(x)).size());
  Eigen::MatrixXd J = Eigen::MatrixXd::Constant(rows, x.size(), kNaN);
  error.resize(x.size());
  for (int j = 0; j < x.size(); ++j) {
    const Derivative d = ridders_derivative(f, x, j, h0[j]);
    if (d.value.size() == rows) J.col(j) = d.value;
    error[j] = d.error;
  }
  return J;
}

}  // namespace conica_test
