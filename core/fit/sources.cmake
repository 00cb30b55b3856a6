# Sources of core/fit, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  fit/fit_options.cpp
  fit/fit_result.cpp
  fit/fitter.cpp
  fit/observed_distribution.cpp
  fit/em_fitter.cpp
  fit/diffuse_separation.cpp
  fit/fresnel_fit.cpp
  fit/accuracy.cpp
  fit/fit_quality.cpp
  fit/lobe_axes.cpp
  fit/closed_form_fit.cpp
  fit/ggx_refinement.cpp
  fit/noise_model.cpp
  fit/robust_loss.cpp
  fit/log_ratio_fit.cpp
  fit/real_data_refinement.cpp
  fit/quality_verdict.cpp
  fit/log_ratio_stage.cpp
)
