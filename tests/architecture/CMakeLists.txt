# The layer order of core/ (docs/architecture.md), checked on the sources.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME core_layers
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR}/core)
set_tests_properties(core_layers PROPERTIES LABELS fast)
