#include "math/box_least_squares.h"

#include <array>
#include <cmath>
#include <cstddef>
#include <utility>

#include "math/errors.h"

namespace brdfmap {

namespace {

double quadratic_value(const BoxQuadratic& q, const BoxPoint& x) {
  double v = 0.0;
  for (int i = 0; i < q.n; ++i) {
    v -= q.b[i] * x[i];
    for (int j = 0; j < q.n; ++j) v += 0.5 * x[i] * q.a[i][j] * x[j];
  }
  return v;
}

/// Solves the free block A_ff x_f = rhs_f in place into x. One and two free variables in closed
/// form, three by Gauss-Jordan elimination with partial pivoting. False when singular.
bool solve_free_block(const BoxQuadratic& q, const int* free_index, int free_count, const double* rhs,
                      BoxPoint& x) {
  if (free_count == 1) {
    const int i = free_index[0];
    if (!(q.a[i][i] > 0.0)) return false;
    x[i] = rhs[0] / q.a[i][i];
    return true;
  }
  if (free_count == 2) {
    const int i = free_index[0], j = free_index[1];
    const double det = q.a[i][i] * q.a[j][j] - q.a[i][j] * q.a[i][j];
    // Relative to the diagonal: below it the two columns are parallel to rounding.
    if (!(det > 1e-14 * q.a[i][i] * q.a[j][j] && det > 0.0)) return false;
    x[i] = (rhs[0] * q.a[j][j] - rhs[1] * q.a[i][j]) / det;
    x[j] = (rhs[1] * q.a[i][i] - rhs[0] * q.a[i][j]) / det;
    return true;
  }
  double m[3][4];
  for (int r = 0; r < free_count; ++r) {
    for (int c = 0; c < free_count; ++c) m[r][c] = q.a[free_index[r]][free_index[c]];
    m[r][free_count] = rhs[r];
  }
  for (int c = 0; c < free_count; ++c) {
    int pivot = c;
    for (int r = c + 1; r < free_count; ++r) {
      if (std::fabs(m[r][c]) > std::fabs(m[pivot][c])) pivot = r;
    }
    if (!(std::fabs(m[pivot][c]) > 1e-300)) return false;
    if (pivot != c) {
      for (int k = 0; k <= free_count; ++k) std::swap(m[c][k], m[pivot][k]);
    }
    for (int r = 0; r < free_count; ++r) {
      if (r == c) continue;
      const double f = m[r][c] / m[c][c];
      for (int k = c; k <= free_count; ++k) m[r][k] -= f * m[c][k];
    }
  }
  for (int r = 0; r < free_count; ++r) x[free_index[r]] = m[r][free_count] / m[r][r];
  return true;
}

/// The bit of variable i in state s (0 free, 1 at the lower bound, 2 at the upper bound).
constexpr unsigned state_bit(int i, int s) { return 1u << (3 * i + s); }

/// One of the 3^n choices: every variable's state, the free variables and the fixed ones (each
/// in increasing order), and the states as bits.
struct BoxChoice {
  std::array<int, 3> state{};
  std::array<int, 3> free_index{};
  std::array<int, 3> fixed_index{};
  int free_count = 0;
  int fixed_count = 0;
  unsigned bits = 0;
};

/// The choices for n variables, in the order of their codes (variable 0 varies fastest).
struct BoxChoices {
  std::array<BoxChoice, 27> choice{};
  int count = 0;
};

constexpr BoxChoices box_choices(int n) {
  BoxChoices out{};
  out.count = 1;
  for (int i = 0; i < n; ++i) out.count *= 3;
  for (int code = 0; code < out.count; ++code) {
    BoxChoice& c = out.choice[static_cast<std::size_t>(code)];
    for (int i = 0, rest = code; i < n; ++i, rest /= 3) {
      const int state = rest % 3;
      c.state[static_cast<std::size_t>(i)] = state;
      c.bits |= state_bit(i, state);
      if (state == 0) {
        c.free_index[static_cast<std::size_t>(c.free_count++)] = i;
      } else {
        c.fixed_index[static_cast<std::size_t>(c.fixed_count++)] = i;
      }
    }
  }
  return out;
}

constexpr std::array<BoxChoices, 3> kBoxChoices = {box_choices(1), box_choices(2), box_choices(3)};

}  // namespace

BoxMinimum minimize_box_quadratic(const BoxQuadratic& q, const std::function<double(const BoxPoint&)>& rank) {
  if (q.n < 1 || q.n > 3) throw InvalidArgument("minimize_box_quadratic: n must be 1, 2 or 3");
  const BoxChoices& choices = kBoxChoices[static_cast<std::size_t>(q.n - 1)];
  // Each variable's value in each state (free: 0 until solved) and the states whose bound is
  // infinite (their choices are skipped), once per call instead of once per choice.
  double value_in[3][3] = {};
  unsigned infinite = 0;
  for (int i = 0; i < q.n; ++i) {
    value_in[i][1] = q.lo[i];
    value_in[i][2] = q.hi[i];
    if (!std::isfinite(q.lo[i])) infinite |= state_bit(i, 1);
    if (!std::isfinite(q.hi[i])) infinite |= state_bit(i, 2);
  }
  BoxMinimum best;
  best.value = INFINITY;
  for (int code = 0; code < choices.count; ++code) {
    const BoxChoice& choice = choices.choice[static_cast<std::size_t>(code)];
    if (choice.bits & infinite) continue;
    BoxPoint x{};
    for (int i = 0; i < q.n; ++i) x[i] = value_in[i][choice.state[i]];
    const int free_count = choice.free_count;
    if (free_count > 0) {
      // The free block's stationary point: A_ff x_f = b_f - A_fc x_c.
      double rhs[3];
      for (int k = 0; k < free_count; ++k) {
        const int i = choice.free_index[k];
        rhs[k] = q.b[i];
        for (int f = 0; f < choice.fixed_count; ++f) {
          const int j = choice.fixed_index[f];
          rhs[k] -= q.a[i][j] * x[j];
        }
      }
      if (!solve_free_block(q, choice.free_index.data(), free_count, rhs, x)) continue;
      bool outside = false;
      for (int k = 0; k < free_count; ++k) {
        const int i = choice.free_index[k];
        if (!(x[i] >= q.lo[i]) || x[i] > q.hi[i]) outside = true;
      }
      if (outside) continue;
    }
    const double v = rank ? rank(x) : quadratic_value(q, x);
    if (std::isfinite(v) && v < best.value) {
      best.found = true;
      best.x = x;
      best.value = v;
    }
  }
  return best;
}

}  // namespace brdfmap
