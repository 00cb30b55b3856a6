# Sources of core/sampling, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  sampling/specular_lobe_sampler.cpp
  sampling/directional_albedo.cpp
)
