// Grouping and binning of the closed-form profile's samples (closed_form_binning.h).
#include "fit/closed_form_binning.h"

#include <algorithm>
#include <cmath>

#include "fit/closed_form_fit.h"
#include "math/equal_directions.h"
#include "model/microfacet_density.h"
#include "model/model_parameters.h"

namespace brdfmap {

DirectionGroups group_half_vectors(const std::vector<ClosedFormSample>& samples) {
  std::vector<Vec3> half_vectors;
  half_vectors.reserve(samples.size());
  for (const ClosedFormSample& p : samples) half_vectors.push_back(p.h);
  return group_equal_directions(half_vectors);
}

AxesRotation axes_rotation(double phi, double alpha_x, double alpha_y) {
  AxesRotation r;
  r.cos_x = std::cos(phi) / alpha_x;
  r.sin_x = std::sin(phi) / alpha_x;
  r.cos_y = std::cos(phi) / alpha_y;
  r.sin_y = std::sin(phi) / alpha_y;
  return r;
}

ClosedFormGroups::ClosedFormGroups(const std::vector<ClosedFormSample>& samples,
                                   const std::vector<double>& exponents, const DirectionGroups* given) {
  const DirectionGroups own = given ? DirectionGroups{} : group_half_vectors(samples);
  const DirectionGroups& groups = given ? *given : own;
  const std::size_t count = static_cast<std::size_t>(groups.count);
  tangent_x_.resize(count);
  tangent_y_.resize(count);
  counts_.assign(count, 0);
  sums_.assign(exponents.size(), std::vector<ClosedFormSums>(count));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const ClosedFormSample& p = samples[i];
    const int g = groups.group[i];
    tangent_x_[g] = p.h.x / p.h.z;
    tangent_y_[g] = p.h.y / p.h.z;
    const double w = p.weight, e = p.lobe_scale;
    const double wee = w * e * e;
    for (int c = 0; c < 3; ++c) {
      totals_.wv[c] += w * p.value[c];
      totals_.wvv[c] += w * p.value[c] * p.value[c];
    }
    for (std::size_t r = 0; r < exponents.size(); ++r) {
      // The terms without q are the same for every exponent: each exponent's sums are whole.
      ClosedFormSums& sum = sums_[r][g];
      sum.wee += wee;
      sum.we += w * e;
      for (int c = 0; c < 3; ++c) sum.wev[c] += w * e * p.value[c];
      const double q = rise_term(p.cos_d, exponents[r]);
      sum.weeq += wee * q;
      sum.weeqq += wee * q * q;
      sum.weq += w * e * q;
      for (int c = 0; c < 3; ++c) sum.weqv[c] += w * e * q * p.value[c];
    }
    ++counts_[g];
    totals_.w += w;
    ++totals_.count;
  }
}

ClosedFormBins ClosedFormGroups::bin(int rise, const AxesRotation& axes, double kappa, int bins) const {
  const double ex = std::exp(-kappa), ey = std::exp(kappa);
  const std::size_t count = counts_.size();
  // Every group's s and bin first: the square roots of zeta do not wait on the sums.
  std::vector<double>& s = s_;
  std::vector<int>& index = index_;
  s.resize(count);
  index.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double x = tangent_x_[i] * axes.cos_x + tangent_y_[i] * axes.sin_x;
    const double y = -tangent_x_[i] * axes.sin_y + tangent_y_[i] * axes.cos_y;
    const double x2 = x * x, y2 = y * y;
    s[i] = x2 * ex + y2 * ey;
    // zeta < 1 for finite s, but rounding can reach 1: the last bin takes it.
    index[i] = std::min(bins - 1, static_cast<int>(elliptical_coordinate(s[i]) * bins));
  }
  std::vector<BinSlot>& slots = slots_;
  slots.assign(static_cast<std::size_t>(bins), BinSlot{});  // zeroed in place, not reallocated
  {
    // The arrays through local pointers: the sums are stored through memcpy (add_sums), which
    // may alias anything, so pointers read from the vectors would be read again every group.
    const ClosedFormSums* sums = sums_[static_cast<std::size_t>(rise)].data();
    const double* group_s = s.data();
    const int* group_bin = index.data();
    const std::size_t* group_count = counts_.data();
    BinSlot* slot_of = slots.data();
    for (std::size_t i = 0; i < count; ++i) {
      BinSlot& slot = slot_of[group_bin[i]];
      slot.wee_s += sums[i].wee * group_s[i];
      add_sums(slot.sums, sums[i]);
      slot.count += group_count[i];
    }
  }
  // Only occupied bins are kept (the error skips the others).
  ClosedFormBins out = totals_;
  std::size_t occupied = 0;
  for (const BinSlot& slot : slots) occupied += slot.count != 0 ? 1 : 0;
  out.bins.reserve(occupied);
  for (int b = 0; b < bins; ++b) {
    const BinSlot& slot = slots[static_cast<std::size_t>(b)];
    if (slot.count == 0) continue;
    ClosedFormBin bin;
    static_cast<ClosedFormSums&>(bin) = slot.sums;
    bin.count = slot.count;
    bin.s = slot.sums.wee > 0.0 ? slot.wee_s / slot.sums.wee : slot.wee_s;
    out.bins.push_back(bin);
  }
  return out;
}

}  // namespace brdfmap
