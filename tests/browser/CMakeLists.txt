# The web viewer in headless Chromium (puppeteer-core from npm: `npm ci` in tests/browser, as
# .ci/test does). Label `browser` only (not fast): ctest -L browser. Screenshots go to
# browser-output/ in this build folder. Without Node.js, Chromium or node_modules the test fails
# and says what is missing.
if(NOT BRDFMAP_BUILD_SERVER OR BRDFMAP_SANITIZE)
  return()
endif()
find_program(BRDFMAP_NODE node)
if(NOT BRDFMAP_NODE)
  set(BRDFMAP_NODE node)
endif()
set(BRDFMAP_CHROMIUM /usr/bin/chromium CACHE FILEPATH "Chromium for the browser tests")
add_test(NAME test_browser_viewer
         COMMAND ${BRDFMAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.js
                 --daemon $<TARGET_FILE:brdfmapd> --cli $<TARGET_FILE:brdfmap>
                 --out ${CMAKE_CURRENT_BINARY_DIR}/browser-output --chromium ${BRDFMAP_CHROMIUM}
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(test_browser_viewer PROPERTIES TIMEOUT 600 LABELS browser)
