# Sources of core/math, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  math/constrained_gmm.cpp
  math/quadrature.cpp
  math/nelder_mead.cpp
  math/incomplete_beta.cpp
  math/golden_section.cpp
  math/box_least_squares.cpp
  math/equal_directions.cpp
)
