# Sources of core/fit, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  fit/fit_options.cpp
  fit/fit_result.cpp
  fit/fitter.cpp
)
