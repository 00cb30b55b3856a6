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
