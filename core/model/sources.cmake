# Sources of core/model, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  model/microfacet_density.cpp
  model/shadowing_table.cpp
  model/model_parameters.cpp
  model/fitted_brdf.cpp
  model/body_reflection.cpp
  model/reconstruct_table.cpp
  model/evaluate_directions.cpp
  model/measured_response.cpp
)
