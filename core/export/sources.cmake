# Sources of core/export, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  export/ggx_approximation.cpp
  export/renderer_material.cpp
  export/renderer_microfacet.cpp
  export/renderer_bsdf.cpp
  export/renderer_bsdf_mitsuba.cpp
  export/renderer_bsdf_pbrt.cpp
  export/renderer_bsdf_materialx.cpp
  export/merl_writer.cpp
  export/brdf_explorer_writer.cpp
  export/rgl_writer.cpp
  export/rgl_round_trip.cpp
  export/fit_export.cpp
)
