#include "math/box_least_squares.h"

#include <cmath>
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

}  // namespace

BoxMinimum minimize_box_quadratic(const BoxQuadratic& q, const std::function<double(const BoxPoint&)>& rank) {
  if (q.n < 1 || q.n > 3) throw InvalidArgument("minimize_box_quadratic: n must be 1, 2 or 3");
  BoxMinimum best;
  best.value = INFINITY;
  int choices = 1;
  for (int i = 0; i < q.n; ++i) choices *= 3;
  for (int code = 0; code < choices; ++code) {
    // state 0 = free, 1 = at the lower bound, 2 = at the upper bound.
    int state[3] = {0, 0, 0};
    for (int i = 0, rest = code; i < q.n; ++i, rest /= 3) state[i] = rest % 3;
    BoxPoint x{};
    int free_index[3], free_count = 0;
    bool skip = false;
    for (int i = 0; i < q.n; ++i) {
      if (state[i] == 0) {
        free_index[free_count++] = i;
      } else {
        x[i] = state[i] == 1 ? q.lo[i] : q.hi[i];
        if (!std::isfinite(x[i])) skip = true;
      }
    }
    if (skip) continue;
    if (free_count > 0) {
      // The free block's stationary point: A_ff x_f = b_f - A_fc x_c.
      double rhs[3];
      for (int k = 0; k < free_count; ++k) {
        const int i = free_index[k];
        rhs[k] = q.b[i];
        for (int j = 0; j < q.n; ++j) {
          if (state[j] != 0) rhs[k] -= q.a[i][j] * x[j];
        }
      }
      if (!solve_free_block(q, free_index, free_count, rhs, x)) continue;
      for (int k = 0; k < free_count; ++k) {
        const int i = free_index[k];
        if (!(x[i] >= q.lo[i]) || x[i] > q.hi[i]) skip = true;
      }
      if (skip) continue;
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
