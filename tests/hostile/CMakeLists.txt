# test_hostile: hostile HTTP input against the real brdfmapd child process (raw sockets,
# httplib client). Needs the daemon binary; zlib builds the gzip bomb.
if(TARGET brdfmapd)
  pkg_check_modules(HOSTILE_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  pkg_check_modules(HOSTILE_ZLIB REQUIRED IMPORTED_TARGET zlib)
  find_package(nlohmann_json 3.2 REQUIRED)
  brdfmap_add_test(test_hostile SOURCES test_hostile_http.cpp
                   LIBS PkgConfig::HOSTILE_HTTPLIB PkgConfig::HOSTILE_ZLIB nlohmann_json::nlohmann_json
                        Threads::Threads)
  add_dependencies(test_hostile brdfmapd)
  # test_hostile_net: two daemons, keep-alive latency, framing, deadlines, SIGTERM bound.
  brdfmap_add_test(test_hostile_net SOURCES test_hostile_net.cpp
                   LIBS PkgConfig::HOSTILE_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
  add_dependencies(test_hostile_net brdfmapd)
endif()
# test_reader_regressions: inputs that once escaped a table reader as a non-FormatError.
brdfmap_add_test(test_reader_regressions SOURCES test_reader_regressions.cpp
                 LIBS brdfmap_json brdfmap_core LABELS fast)
# test_hostile_store: the job store under hostile names, racing DELETEs, paging (issue 11).
if(TARGET brdfmapd)
  brdfmap_add_test(test_hostile_store SOURCES test_hostile_store.cpp
                   LIBS PkgConfig::HOSTILE_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
  add_dependencies(test_hostile_store brdfmapd)
endif()
# test_framing_judge: ambiguous framing, unbounded chunked bodies, the token as sent and nosniff
# over raw sockets (issue 28).
if(TARGET brdfmapd)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME test_framing_judge
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_framing_judge.py
                   $<TARGET_FILE:brdfmapd>)
  set_tests_properties(test_framing_judge PROPERTIES LABELS slow TIMEOUT 300)
endif()
# test_hostile_memory: VmRSS bounded per hostile request (issue 28: D4, D5, D7, D8), each case at
# most 64 MiB above idle and back within 32 MiB 10 s after. Not in a sanitizer build, whose
# allocator's memory is not the daemon's.
if(TARGET brdfmapd AND NOT BRDFMAP_SANITIZE)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME test_hostile_memory
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_hostile_memory.py
                   $<TARGET_FILE:brdfmapd>)
  set_tests_properties(test_hostile_memory PROPERTIES LABELS slow TIMEOUT 900 RUN_SERIAL TRUE)
endif()
# test_frozen_database: PostgreSQL SIGSTOPped 12 s under brdfmapd --store postgres and waves of
# database-bound requests (issue 28, D9): every request answered within 2 s, /livez p99 <= 50 ms,
# no address in a 503. Starts its own cluster (initdb, as nobody when root). Latency bounds: not
# in a sanitizer build.
if(TARGET brdfmapd AND NOT BRDFMAP_SANITIZE)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME test_frozen_database
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_frozen_database.py
                   $<TARGET_FILE:brdfmapd>)
  set_tests_properties(test_frozen_database PROPERTIES LABELS slow TIMEOUT 300)
endif()
