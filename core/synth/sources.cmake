# Sources of core/synth, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  synth/analytic_brdfs.cpp
  synth/sample_table.cpp
  synth/coated_paint.cpp
)
