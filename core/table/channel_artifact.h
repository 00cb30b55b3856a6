// A goniometer's wavelength column that stays lobe-bright towards grazing while the other
// columns fall. A Light Tec Mini-Diff V2 does this on its specular scans at large incidence: at
// theta_i = 60 deg, in the plane of incidence, the 465 nm value stays at 8-10 1/sr from
// theta_s = 65 deg to 75 deg while 630 nm falls from the peak's 13.6 to 0.5, as a lobe's tail
// does. No reflectance does that: a highlight's colour is its Fresnel factor's, which changes
// slowly with angle, and where a lobe's tail meets a coloured body the values are the body's,
// not a peak's. A fit that follows such a column bends its lobe or its amplitude for every
// direction; one that down-weights it still counts it as a miss of its own rows. This finds the
// column from the values alone, so that the fit can leave it out and say where (fit/fitter.h).
//
// Tables with fine scans only: a scan is the observed samples of one (theta_i, phi_i, phi_o)
// in theta_o order, gridded or scattered, with at least 8 nodes at most 2.5 deg apart (UTIA's
// 15 deg steps never qualify, nor a scan with a hole; a grid whose theta_o nodes are all farther
// apart than 2.5 deg returns before any grouping, since every fit asks). The scan's peak is its node with the largest
// dimmest channel (a bright column can outshine the peak in the mean, never in the minimum); the
// scan takes part when the peak's mean is at least 20x the table's body (the median of the
// channels' mean over all samples). Beyond the peak, towards the horizon, a node is divergent when
//   - its channels' ratio max/min is at least 2.5x the ratio at the peak (the highlight's colour),
//   - its brightest channel is still at least 10x the body (a lobe's value, not a body's), and
//   - that channel keeps at least a quarter of its own value at the peak (it stays; a lobe's tail
//     falls by orders of magnitude over the same angles).
// The artifact is the run of divergent nodes that reaches the scan's last observed node, when it
// is at least 3 nodes long. RGB tables only.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "table/brdf_table.h"

namespace brdfmap {

/// One scan's artifact: the nodes from theta_o_from to theta_o_to (degrees), where `channel`
/// stays bright.
struct ChannelArtifactRun {
  double theta_i_deg = 0.0;
  double phi_i_deg = 0.0;
  double phi_o_deg = 0.0;
  double theta_o_from_deg = 0.0;
  double theta_o_to_deg = 0.0;
  int channel = 0;             ///< the column that stays bright (at the run's last node)
  double bright_value = 0.0;   ///< that channel's value at the last node
  double dim_value = 0.0;      ///< the dimmest channel's value there
};

struct ChannelArtifact {
  std::vector<std::size_t> samples;      ///< indices into table.samples, ascending
  std::vector<ChannelArtifactRun> runs;  ///< one per scan, in scan order
};

/// The table's wavelength-column artifacts (empty when it has none, no fine scans or is not RGB).
ChannelArtifact detect_channel_artifact(const BrdfTable& table);

/// Where the artifact is, for a note: its longest run, "theta_i 60, phi_o 0 deg, theta_o
/// 64-75 deg: b at 17.9 1/sr against 0.68" (channels r, g, b in the table's order). Empty when
/// the artifact has no run.
std::string describe_longest_run(const ChannelArtifact& artifact);

/// The table with the artifact's samples marked missing (values NaN).
BrdfTable without_samples(const BrdfTable& table, const std::vector<std::size_t>& samples);

}  // namespace brdfmap
