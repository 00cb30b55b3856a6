cmake_minimum_required(VERSION 3.22)
project(brdfmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BRDFMAP_BUILD_TESTS "Build the unit and integration tests" ON)
option(BRDFMAP_BUILD_SERVER "Build the brdfmapd HTTP service" ON)
option(BRDFMAP_BUILD_BENCH "Build the benchmarks" ON)
option(BRDFMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BRDFMAP_WERROR "Treat warnings as errors" OFF)

# One warnings target that every project target links.
add_library(brdfmap_warnings INTERFACE)
target_compile_options(brdfmap_warnings INTERFACE -Wall -Wextra -Wshadow)
if(BRDFMAP_WERROR)
  target_compile_options(brdfmap_warnings INTERFACE -Werror)
endif()
if(BRDFMAP_SANITIZE)
  target_compile_options(brdfmap_warnings INTERFACE -fsanitize=address,undefined
                                                    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(brdfmap_warnings INTERFACE -fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # Why: GCC 12 with -fsanitize reports -Wmaybe-uninitialized inside libstdc++'s <regex>
    # (std::__detail::_StateT, pulled in by httplib.h); the warning is a known false positive
    # of the instrumented build and is not raised by the Release build, which keeps it.
    target_compile_options(brdfmap_warnings INTERFACE -Wno-maybe-uninitialized)
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# Found here so that every directory sees the imported targets (they are directory-scoped).
find_package(nlohmann_json 3.2 REQUIRED)
find_package(PkgConfig REQUIRED)
# zlib: the PNG encoder of brdfmap_image (and its test's independent decoder).
find_package(ZLIB REQUIRED)
# libpq, the C client of the PostgreSQL job store (Debian libpq-dev); the store and its tests.
if(BRDFMAP_BUILD_SERVER)
  pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
endif()

add_subdirectory(core)
add_subdirectory(server)
if(BRDFMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(BRDFMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
