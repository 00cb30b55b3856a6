add_executable(brdfmap
  main.cpp
  args.cpp
  cmd_info.cpp
  cmd_convert.cpp
  cmd_synth.cpp
  cmd_fit.cpp
  cmd_eval.cpp
  cmd_table.cpp
  cmd_render.cpp
  cmd_plot.cpp
  cmd_export.cpp
)
target_include_directories(brdfmap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(brdfmap PRIVATE BRDFMAP_VERSION="${PROJECT_VERSION}")
target_link_libraries(brdfmap PRIVATE brdfmap_core brdfmap_json brdfmap_image brdfmap_warnings)
install(TARGETS brdfmap RUNTIME DESTINATION bin)
