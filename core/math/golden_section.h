// Golden-section search for the minimum of a function of one variable on a bracket (the lobe
// axes, the closed form's axis-ratio refinement and the shared Fresnel rise, fit/). No
// derivatives; each step keeps one probe and evaluates one new one.
#pragma once

#include <functional>

namespace brdfmap {

struct GoldenSectionOptions {
  /// Bracket reductions after the first two probes.
  int max_iterations = 100;
  /// The search stops once the bracket is no wider than this. Near a smooth minimum the cost
  /// tells probes apart only down to about sqrt(machine epsilon) |x|: below that the comparisons
  /// are rounding and the bracket still holds the minimum only to that accuracy.
  double x_tolerance = 0.0;
  /// Which probe an exact tie keeps: the left one (the bracket moves left) or the right one.
  /// Ties are real where a cost is flat or saturated, and there either end is a valid answer.
  bool ties_keep_left = true;
};

/// One evaluation of the cost. A cost that warm-starts an inner solve can start it from the
/// state it kept for probe `beside`, the probe carried over from the previous bracket and the
/// new one's neighbour.
struct GoldenSectionProbe {
  double x = 0.0;
  int index = 0;    ///< evaluation order, from 0
  int beside = -1;  ///< index of the probe kept from the previous bracket; -1 for the first two
};

struct GoldenSectionResult {
  double x = 0.0;  ///< the better of the two final probes
  double value = 0.0;
  int index = 0;  ///< its GoldenSectionProbe::index
  int evaluations = 0;
};

/// Minimises `cost` on [lo, hi], assumed unimodal there. Every probe lies inside the bracket
/// and the result is a probe, never a bound. A NaN at either probe moves the bracket right.
GoldenSectionResult minimize_golden_section(const std::function<double(const GoldenSectionProbe&)>& cost,
                                            double lo, double hi, const GoldenSectionOptions& options);

/// The same for a cost of x alone.
GoldenSectionResult minimize_golden_section(const std::function<double(double)>& cost, double lo, double hi,
                                            const GoldenSectionOptions& options);

}  // namespace brdfmap
