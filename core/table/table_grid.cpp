#include "table/table_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "math/errors.h"

namespace brdfmap {
namespace {

/// The distinct values of `values`, sorted. Gridded tables hold a few dozen distinct angles in
/// long runs, so values are first gathered into a small sorted set (a run costs one comparison
/// per value) and only data with many distinct values falls back to sorting them all.
std::vector<double> distinct_sorted(std::vector<double> values) {
  std::vector<double> distinct;
  constexpr std::size_t kSmallSet = 1024;
  bool small = true;
  for (std::size_t i = 0; i < values.size() && small; ++i) {
    const double value = values[i];
    if (i > 0 && value == values[i - 1]) continue;
    const auto it = std::lower_bound(distinct.begin(), distinct.end(), value);
    if (it != distinct.end() && *it == value) continue;
    distinct.insert(it, value);
    small = distinct.size() <= kSmallSet;
  }
  if (small) return distinct;
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

/// Position of `value` in a sorted axis, or npos when it is not an axis value.
std::size_t axis_position(const std::vector<double>& axis, double value) {
  const auto it = std::lower_bound(axis.begin(), axis.end(), value);
  if (it == axis.end() || *it != value) return static_cast<std::size_t>(-1);
  return static_cast<std::size_t>(it - axis.begin());
}

/// Node indices of samples, remembering the last position on each axis: consecutive rows of a
/// gridded file share theta_i, phi_i and theta_o and step phi_o by one node, so most lookups
/// end at the first or second comparison instead of a binary search.
class NodeLocator {
 public:
  explicit NodeLocator(const RegularGrid& grid) : grid_(grid) {}

  /// Sets `index` and returns true when `s` lies on a node of the grid.
  bool locate(const BrdfSample& s, std::size_t& index) {
    const std::size_t a = position(0, grid_.theta_i, s.theta_i);
    const std::size_t b = position(1, grid_.phi_i, s.phi_i);
    const std::size_t c = position(2, grid_.theta_o, s.theta_o);
    const std::size_t d = position(3, grid_.phi_o, s.phi_o);
    const std::size_t npos = static_cast<std::size_t>(-1);
    if (a == npos || b == npos || c == npos || d == npos) return false;
    index = grid_.index(a, b, c, d);
    return true;
  }

 private:
  std::size_t position(int axis, const std::vector<double>& values, double value) {
    std::size_t& last = last_[static_cast<std::size_t>(axis)];
    if (last < values.size() && values[last] == value) return last;
    if (last + 1 < values.size() && values[last + 1] == value) return ++last;
    const std::size_t found = axis_position(values, value);
    if (found != static_cast<std::size_t>(-1)) last = found;
    return found;
  }

  const RegularGrid& grid_;
  std::array<std::size_t, 4> last_{};
};

bool axis_matches(const std::vector<double>& axis, const std::vector<double>& expected) {
  if (axis.size() != expected.size()) return false;
  for (std::size_t i = 0; i < axis.size(); ++i) {
    if (std::abs(axis[i] - expected[i]) > 1e-9) return false;
  }
  return true;
}

}  // namespace

std::optional<RegularGrid> find_regular_grid(const std::vector<BrdfSample>& samples) {
  if (samples.empty()) return std::nullopt;
  std::vector<double> ti, pi_, to, po;
  ti.reserve(samples.size());
  pi_.reserve(samples.size());
  to.reserve(samples.size());
  po.reserve(samples.size());
  for (const BrdfSample& s : samples) {
    ti.push_back(s.theta_i);
    pi_.push_back(s.phi_i);
    to.push_back(s.theta_o);
    po.push_back(s.phi_o);
  }
  RegularGrid grid;
  grid.theta_i = distinct_sorted(std::move(ti));
  grid.phi_i = distinct_sorted(std::move(pi_));
  grid.theta_o = distinct_sorted(std::move(to));
  grid.phi_o = distinct_sorted(std::move(po));
  // Multiply in floating point first: the product of four axis sizes can overflow size_t
  // for scattered data with all-distinct angles.
  const double nodes = static_cast<double>(grid.theta_i.size()) * grid.phi_i.size() *
                       grid.theta_o.size() * grid.phi_o.size();
  if (nodes > 2.0 * static_cast<double>(samples.size())) return std::nullopt;
  std::vector<bool> seen(grid.size(), false);
  NodeLocator locator(grid);
  for (const BrdfSample& s : samples) {
    std::size_t index = 0;
    if (!locator.locate(s, index) || seen[index]) return std::nullopt;
    seen[index] = true;
  }
  return grid;
}

void arrange_on_grid(BrdfTable& table, const RegularGrid& grid) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Every node present and already in grid order (a UTIA file, a table brdfmap wrote): the
  // samples stay where they are, without a reordered copy of the whole table.
  if (table.samples.size() == grid.size()) {
    NodeLocator in_order(grid);
    std::size_t position = 0;
    for (std::size_t index = 0; position < table.samples.size(); ++position) {
      if (!in_order.locate(table.samples[position], index) || index != position) break;
    }
    if (position == table.samples.size()) {
      table.grid = grid;
      return;
    }
  }
  std::vector<BrdfSample> ordered(grid.size());
  std::vector<bool> filled(grid.size(), false);
  NodeLocator locator(grid);
  for (const BrdfSample& s : table.samples) {
    std::size_t index = 0;
    if (!locator.locate(s, index)) {
      throw InvalidArgument("arrange_on_grid: a sample does not lie on the grid");
    }
    ordered[index] = s;
    filled[index] = true;
  }
  for (std::size_t a = 0; a < grid.theta_i.size(); ++a)
    for (std::size_t b = 0; b < grid.phi_i.size(); ++b)
      for (std::size_t c = 0; c < grid.theta_o.size(); ++c)
        for (std::size_t d = 0; d < grid.phi_o.size(); ++d) {
          const std::size_t index = grid.index(a, b, c, d);
          if (filled[index]) continue;
          BrdfSample& s = ordered[index];
          s.theta_i = grid.theta_i[a];
          s.phi_i = grid.phi_i[b];
          s.theta_o = grid.theta_o[c];
          s.phi_o = grid.phi_o[d];
          s.value = {nan, nan, nan};
          s.missing = true;
        }
  table.samples = std::move(ordered);
  table.grid = grid;
}

bool grid_if_regular(BrdfTable& table) {
  const auto grid = find_regular_grid(table.samples);
  if (!grid) return false;
  arrange_on_grid(table, *grid);
  return true;
}

RegularGrid utia_grid() {
  RegularGrid grid;
  for (int i = 0; i < 6; ++i) grid.theta_i.push_back(degrees_to_radians(15.0 * i));
  for (int i = 0; i < 48; ++i) grid.phi_i.push_back(degrees_to_radians(7.5 * i));
  grid.theta_o = grid.theta_i;
  grid.phi_o = grid.phi_i;
  return grid;
}

bool is_utia_grid(const RegularGrid& grid) {
  const RegularGrid expected = utia_grid();
  return axis_matches(grid.theta_i, expected.theta_i) && axis_matches(grid.phi_i, expected.phi_i) &&
         axis_matches(grid.theta_o, expected.theta_o) && axis_matches(grid.phi_o, expected.phi_o);
}

}  // namespace brdfmap
