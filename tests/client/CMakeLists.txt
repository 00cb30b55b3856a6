# The Python client (clients/python) against a real brdfmapd that the test starts itself on a
# free loopback port with a temporary data directory.
if(NOT BRDFMAP_BUILD_SERVER OR NOT TARGET brdfmapd)
  return()
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(BRDFMAP_CLIENT_LABEL slow)
if(BRDFMAP_SANITIZE)
  set(BRDFMAP_CLIENT_LABEL sanitizer)
endif()
add_test(NAME client_python
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_client.py
                 $<TARGET_FILE:brdfmapd> $<TARGET_FILE:brdfmap>)
set_tests_properties(client_python PROPERTIES TIMEOUT 900 LABELS ${BRDFMAP_CLIENT_LABEL})
