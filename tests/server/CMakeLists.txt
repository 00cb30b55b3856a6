# Service tests. test_service_units: the parts without HTTP (one ctest per TEST_CASE).
# test_service_http / test_service_process: the real brdfmapd over HTTP. They run as one ctest
# each (not one per TEST_CASE) so the shared daemon and its shared fit are made once.
if(NOT BRDFMAP_BUILD_SERVER)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(BRDFMAP_OPENAPI_JSON ${CMAKE_CURRENT_BINARY_DIR}/openapi.json)
add_custom_command(OUTPUT ${BRDFMAP_OPENAPI_JSON}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/openapi_to_json.py
          ${PROJECT_SOURCE_DIR}/api/openapi.yaml ${BRDFMAP_OPENAPI_JSON}
  DEPENDS ${PROJECT_SOURCE_DIR}/api/openapi.yaml ${CMAKE_CURRENT_SOURCE_DIR}/openapi_to_json.py
  COMMENT "api/openapi.yaml -> openapi.json for the service tests")
add_custom_target(brdfmap_openapi_json DEPENDS ${BRDFMAP_OPENAPI_JSON})

add_library(brdfmap_service_harness STATIC service_harness.cpp spec_checker.cpp)
target_include_directories(brdfmap_service_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(brdfmap_service_harness PUBLIC
  BRDFMAP_BINARY_DIR="${PROJECT_BINARY_DIR}" BRDFMAP_OPENAPI_JSON="${BRDFMAP_OPENAPI_JSON}")
target_link_libraries(brdfmap_service_harness PUBLIC brdfmap_service brdfmap_json brdfmap_core
                      PRIVATE brdfmap_warnings)
add_dependencies(brdfmap_service_harness brdfmap_openapi_json)

brdfmap_add_test(test_service_units SOURCES test_service_units.cpp test_option_tables.cpp
                 test_heap_release.cpp test_job_document.cpp
                 LIBS brdfmap_service_harness brdfmap_service LABELS fast)
target_compile_definitions(test_service_units PRIVATE BRDFMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(BRDFMAP_SERVICE_LABEL slow)
if(BRDFMAP_SANITIZE)
  set(BRDFMAP_SERVICE_LABEL sanitizer)
endif()
foreach(suite http process)
  add_executable(test_service_${suite} test_service_${suite}.cpp)
  target_link_libraries(test_service_${suite} PRIVATE brdfmap_catch_main brdfmap_service_harness
                        brdfmap_warnings)
  target_compile_definitions(test_service_${suite} PRIVATE BRDFMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The shared test files of other folders (table/rgl_test_file.h).
  target_include_directories(test_service_${suite} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_dependencies(test_service_${suite} brdfmapd)
  add_test(NAME test_service_${suite} COMMAND test_service_${suite} --durations yes)
  set_tests_properties(test_service_${suite} PROPERTIES TIMEOUT 900 LABELS ${BRDFMAP_SERVICE_LABEL})
endforeach()
# The README's curl walkthrough, run as written (it cannot go stale).
add_test(NAME service_walkthrough
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/walkthrough.sh
                 ${PROJECT_BINARY_DIR}/server/daemon/brdfmapd ${PROJECT_BINARY_DIR}/server/cli/brdfmap)
set_tests_properties(service_walkthrough PROPERTIES TIMEOUT 900 LABELS ${BRDFMAP_SERVICE_LABEL})
