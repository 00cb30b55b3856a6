# test_faults: kill -9 during fits and a full (tmpfs) data directory, against the real
# brdfmapd child process. Shares the child-process helpers of tests/hostile.
if(TARGET brdfmapd)
  pkg_check_modules(FAULTS_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(nlohmann_json 3.2 REQUIRED)
  brdfmap_add_test(test_faults SOURCES test_faults.cpp
                   LIBS PkgConfig::FAULTS_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads
                   LABELS container)
  add_dependencies(test_faults brdfmapd)
endif()
# test_store_faults: a data directory that turns read-only under the daemon (issue 11).
if(TARGET brdfmapd)
  brdfmap_add_test(test_store_faults SOURCES test_store_faults.cpp
                   LIBS PkgConfig::FAULTS_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
  add_dependencies(test_store_faults brdfmapd)
endif()
