# Sources of core/table, listed explicitly. Paths relative to core/.
list(APPEND BRDFMAP_CORE_SOURCES
  table/brdf_table.cpp
  table/table_grid.cpp
  table/table_interpolator.cpp
  table/table_summary.cpp
  table/table_isotropy.cpp
  table/horizon_taper.cpp
  table/channel_artifact.cpp
)
