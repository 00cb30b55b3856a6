// The samples of the closed-form profile fit (closed_form_fit.h) grouped by half vector and
// binned in the elliptical coordinate zeta(s): inside a bin t(beta s; nu) is taken constant, so a
// trial of (beta, nu) costs O(bins). The fit bins again for every trial of the axes' ratio and
// angle (tens of times per fit, each over ~29,000 groups of a UTIA table), so binning is kept to
// one pass over short arrays: per rise exponent only that exponent's sums, the bin of every
// group computed first (independent square roots) and the sums added after (a chain through
// memory when neighbouring groups share a bin).
//
// Every sum is added in sample order within a group and in group order within a bin, whatever
// the layout: the bins' numbers do not depend on how they are computed.
#pragma once

#include <array>
#include <cstddef>
#include <cstring>
#include <vector>

#include "math/conventions.h"
#include "math/double_pair.h"
#include "math/equal_directions.h"

namespace brdfmap {

struct ClosedFormSample;

/// The sums of one bin, or of one group of samples with the same half vector (which always
/// share a bin), for one rise exponent's term q = (1 - k1.h)^n; w = cos^2 theta_i, E the lobe
/// scale, v the value (closed_form_fit.h).
struct ClosedFormSums {
  double wee = 0.0;   ///< sum w E^2
  double we = 0.0;    ///< sum w E
  std::array<double, 3> wev{};   ///< sum w E v_c
  double weeq = 0.0;  ///< sum w E^2 q
  double weeqq = 0.0; ///< sum w E^2 q^2
  double weq = 0.0;   ///< sum w E q
  std::array<double, 3> weqv{};  ///< sum w E q v_c
};

// The sums as eleven consecutive doubles, read and added two at a time (math/double_pair.h):
// pairs 0-4 are (wee, we), (wev_0, wev_1), (wev_2, weeq), (weeqq, weq), (weqv_0, weqv_1), the
// last double alone is weqv_2.
static_assert(offsetof(ClosedFormSums, we) == 8 && offsetof(ClosedFormSums, wev) == 16 &&
                  offsetof(ClosedFormSums, weeq) == 40 && offsetof(ClosedFormSums, weeqq) == 48 &&
                  offsetof(ClosedFormSums, weq) == 56 && offsetof(ClosedFormSums, weqv) == 64 &&
                  sizeof(ClosedFormSums) == 88,
              "ClosedFormSums: eleven doubles, in the order the pairs read them");
constexpr int kSumPairs = 5;

/// Pair k (0 to kSumPairs - 1) of the sums.
inline DoublePair sum_pair(const ClosedFormSums& sums, int k) {
  DoublePair v;
  std::memcpy(&v, reinterpret_cast<const unsigned char*>(&sums) + 16 * k, sizeof v);
  return v;
}

/// to += from, each of the eleven sums on its own (the same additions as one by one).
inline void add_sums(ClosedFormSums& to, const ClosedFormSums& from) {
  unsigned char* bytes = reinterpret_cast<unsigned char*>(&to);
  for (int k = 0; k < kSumPairs; ++k) {
    const DoublePair v = sum_pair(to, k) + sum_pair(from, k);
    std::memcpy(bytes + 16 * k, &v, sizeof v);
  }
  to.weqv[2] += from.weqv[2];
}

struct ClosedFormBin : ClosedFormSums {
  double s = 0.0;          ///< representative s (w E^2-weighted mean)
  std::size_t count = 0;   ///< samples in the bin
};

/// The occupied bins (in order of zeta) and the sums over all samples that do not depend on t.
struct ClosedFormBins {
  std::vector<ClosedFormBin> bins;
  std::array<double, 3> wv{}, wvv{};  ///< sum w v_c, sum w v_c^2
  double w = 0.0;                     ///< sum w
  std::size_t count = 0;              ///< samples
  /// Scratch of the error at a trial shape (closed_form_fit.cpp): t per bin, kept between its
  /// hundreds of trials on these bins. Not part of the bins' value.
  mutable std::vector<double> slope_scratch;
};

/// The samples' half vectors grouped (group_equal_directions, +0 and -0 equal).
DirectionGroups group_half_vectors(const std::vector<ClosedFormSample>& samples);

/// The lobe's base axes turned by an angle, as the coefficients that take a half vector's slopes
/// (h_x / h_z, h_y / h_z) to (x / alpha_x, y / alpha_y) on the axes.
struct AxesRotation {
  double cos_x = 1.0, sin_x = 0.0;  ///< cos and sin of the axes' angle over alpha_x
  double cos_y = 1.0, sin_y = 0.0;  ///< the same over alpha_y
};

/// The axes at angle phi (radians) with roughnesses alpha_x, alpha_y.
AxesRotation axes_rotation(double phi, double alpha_x, double alpha_y);

/// The samples grouped by half vector (math/equal_directions.h), with per group and rise
/// exponent the sums of ClosedFormSums: each binning visits the groups, not the samples.
class ClosedFormGroups {
 public:
  /// `exponents`: the candidate rise exponents n, at least one; `groups`: the samples' half
  /// vectors grouped (group_half_vectors), or null to group them here.
  ClosedFormGroups(const std::vector<ClosedFormSample>& samples, const std::vector<double>& exponents,
                   const DirectionGroups* groups = nullptr);

  /// The samples binned on `bins` bins of zeta(s) for rise exponent `rise` (an index into the
  /// exponents), s = (x / alpha_x)^2 e^-kappa + (y / alpha_y)^2 e^kappa on the axes `axes`.
  ClosedFormBins bin(int rise, const AxesRotation& axes, double kappa, int bins) const;

 private:
  /// One bin while it is filled: sum w E^2 s (for the representative s), the sums, the samples.
  struct BinSlot {
    double wee_s = 0.0;
    ClosedFormSums sums;
    std::size_t count = 0;
  };

  std::vector<double> tangent_x_, tangent_y_;  ///< per group: h_x / h_z, h_y / h_z
  std::vector<std::size_t> counts_;            ///< per group: samples
  std::vector<std::vector<ClosedFormSums>> sums_;  ///< per rise exponent, per group
  ClosedFormBins totals_;                      ///< wv, wvv, w, count; no bins
  // Scratch of bin(), kept between calls (not state: every call overwrites it): a fit bins ~100
  // times, and fresh arrays of this size cost their zeroing and, past the allocator's mapping
  // threshold, page faults.
  mutable std::vector<double> s_;
  mutable std::vector<int> index_;
  mutable std::vector<BinSlot> slots_;
};

}  // namespace brdfmap
