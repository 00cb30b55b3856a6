# The PostgreSQL job store against a real server started by each test (PostgresServer).
if(NOT BRDFMAP_BUILD_SERVER)
  return()
endif()
add_library(brdfmap_postgres_server STATIC postgres_server.cpp)
target_include_directories(brdfmap_postgres_server PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(brdfmap_postgres_server PUBLIC PkgConfig::LIBPQ PRIVATE brdfmap_warnings)

brdfmap_add_test(test_postgres_job_store SOURCES test_postgres_job_store.cpp
                 LIBS brdfmap_postgres_store brdfmap_postgres_server LABELS slow)
