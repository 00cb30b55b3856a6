# brdfmap_json: JSON documents (the JSON table format, fit.json). JSON lives only in server/.
find_package(nlohmann_json 3.2 REQUIRED)
add_library(brdfmap_json STATIC
  table_json.cpp
  table_io.cpp
  fit_json.cpp
  light_spec.cpp
  viewer_model.cpp
)
target_include_directories(brdfmap_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(brdfmap_json PUBLIC brdfmap_core nlohmann_json::nlohmann_json
                                   PRIVATE brdfmap_warnings)
