// Names of the fit status values.
#include "fit/fit_result.h"

#include <algorithm>

namespace brdfmap {


const char* to_string(FitStatus status) {
  switch (status) {
    case FitStatus::converged: return "converged";
    case FitStatus::iteration_cap: return "iteration_cap";
    case FitStatus::failed: return "failed";
  }
  return "?";
}

}  // namespace brdfmap
