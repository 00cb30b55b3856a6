// Diffuse/specular separation (docs/method.md section 1: "the paper separates rho_d first").
//
// Method (documented in docs/fitting.md): per channel, rho_d = pi * (the 10th percentile of the
// observed values among samples whose half vector is at least 40 degrees from the normal and
// whose directions are both within 60 degrees of it; those samples are first averaged within
// groups of similar half vector, so that zero-mean noise does not bias the percentile low),
// clamped to >= 0. Far from the mirror direction a glossy lobe is small, and a low percentile
// is robust to the lobe's remaining tail, to noise and to detector negatives; holes simply do
// not enter. When fewer than 64 samples qualify, all observed samples are used. The fitter
// keeps rho_d fixed (fitter.cpp says why) and fits the specular amplitude against it.
#pragma once

#include "math/conventions.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// Settings of estimate_diffuse_albedo.
struct DiffuseSeparationSettings {
  double min_theta_h = 0.6981317007977318;  ///< 40 degrees: samples closer to n are skipped
  double percentile = 0.1;                  ///< which order statistic of pi * f is taken
  int min_samples = 64;                     ///< fewer qualifying samples: use all of them
  double min_cos_theta = 0.5;               ///< skip samples with theta_i or theta_o > 60 deg
  /// theta_h width (radians, 5 deg) of the half-vector groups whose mean values enter the
  /// percentile (weighted by group size) instead of the raw samples (noise averages out); <= 0: off.
  double group_theta_h = 0.08726646259971647;
  int group_phi_count = 12;   ///< phi_h groups over the full circle (30 deg each)
  int min_group_size = 1;     ///< smaller groups are left out
  /// Fewer usable groups: percentile of the raw far samples. 4, not more: a goniometer scan
  /// with a few incidences has only a handful of far half-vector groups, and the raw percentile
  /// it would fall back to is biased low by about 1.3 noise sigmas.
  int min_groups = 4;
};

/// Robust initial rho_d per channel (see the file comment). Never negative; 0 for an empty table.
Rgb estimate_diffuse_albedo(const BrdfTable& table, const DiffuseSeparationSettings& settings = {});

}  // namespace brdfmap
