# The PostgreSQL job store against a real server started by each test (PostgresServer).
if(NOT BRDFMAP_BUILD_SERVER)
  return()
endif()
add_library(brdfmap_postgres_server STATIC postgres_server.cpp)
target_include_directories(brdfmap_postgres_server PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(brdfmap_postgres_server PUBLIC PkgConfig::LIBPQ PRIVATE brdfmap_warnings)

brdfmap_add_test(test_postgres_job_store SOURCES test_postgres_job_store.cpp
                 LIBS brdfmap_postgres_store brdfmap_postgres_server LABELS slow)

# Three brdfmapd --store postgres replicas on one database: kill -9 mid-fit, a database
# outage, a replica started late (the daemon as a child process, tests/hostile's helpers).
if(TARGET brdfmapd)
  pkg_check_modules(REPLICAS_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(nlohmann_json 3.2 REQUIRED)
  brdfmap_add_test(test_replicas SOURCES test_replicas.cpp
                   LIBS brdfmap_postgres_server PkgConfig::REPLICAS_HTTPLIB
                        nlohmann_json::nlohmann_json Threads::Threads LABELS slow)
  add_dependencies(test_replicas brdfmapd)
endif()

# The HTTP suite against brdfmapd --store postgres: the same API and answers as the embedded
# store gives (the suite itself runs against the embedded store as test_service_http).
if(TARGET brdfmapd AND TARGET test_service_http)
  add_test(NAME http_suite_postgres
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/http_suite_postgres.sh ${PROJECT_BINARY_DIR})
  if(BRDFMAP_SANITIZE)
    set_tests_properties(http_suite_postgres PROPERTIES LABELS sanitizer TIMEOUT 600)
  else()
    set_tests_properties(http_suite_postgres PROPERTIES LABELS slow TIMEOUT 600)
  endif()
endif()
