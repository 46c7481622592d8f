cmake_minimum_required(VERSION 3.25)
project(shearbox VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the engine is the product, and a Debug engine is ~20x slower.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHEARBOX_WERROR "Treat compiler warnings as errors" OFF)
option(SHEARBOX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHEARBOX_TSAN "Build with ThreadSanitizer (the queue, workers and thread team)" OFF)
option(SHEARBOX_BUILD_TESTS "Build the doctest suite" ON)
option(SHEARBOX_BUILD_BENCH "Build the benchmarks" ON)
option(SHEARBOX_UNITY "Unity-build the service, the CLI and the service tests (see shearbox_unity)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Dependencies, all from Debian 12 packages (scripts/debian-packages.txt).
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(doctest REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled shared library with only a pkg-config file; its cflags carry
# the OpenSSL/zlib/brotli macros the library was built with, and compiling without them gives a
# Request/Response layout different from the library's.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The PostgreSQL store's client library (libpq-dev); through pkg-config, as CMake's FindPostgreSQL
# also looks for the server's headers, which the client does not need.
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

# Warnings and flags shared by every target of the project.
add_library(shearbox_flags INTERFACE)
target_compile_options(shearbox_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  # sqrt without errno: lets the compiler emit one instruction in the contact loop. This changes
  # nothing but errno (no -ffast-math: results stay IEEE and NaN/Inf detection keeps working).
  -fno-math-errno)
if(SHEARBOX_WERROR)
  target_compile_options(shearbox_flags INTERFACE -Werror)
endif()
if(SHEARBOX_SANITIZE)
  target_compile_options(shearbox_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=undefined)
  target_link_options(shearbox_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(shearbox_flags INTERFACE SHEARBOX_SANITIZED=1)
endif()
if(SHEARBOX_TSAN)
  target_compile_options(shearbox_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(shearbox_flags INTERFACE -fsanitize=thread)
  target_compile_definitions(shearbox_flags INTERFACE SHEARBOX_SANITIZED=1)
endif()
# Sanitizer builds compile for the reports and the suite's run time, not for shipping:
# - line tables only (-g1): a report needs file:line, not variables; full -g costs ~20 % more
#   compile time under ASan+UBSan;
# - -O0 for the service, the API layer, the CLI and the tests, which the instrumentation makes
#   compile 2x slower at each step up (tests/server/test_api.cpp under ASan+UBSan: 44 s at -O0,
#   91 s at -O1, -g1, two compiles side by side) and which do not take the suite's time: they
#   wait on sockets, SQLite and the engine. ASan and UBSan report at -O0 as at -O1 (the ASan docs
#   suggest -O1 for run time, which is the engine's, and the engine keeps -O2);
# - -O2 kept for the targets that carry the property SHEARBOX_HOT (the engine, the analyses and
#   engine_tests), where the suite spends its run time. Measured side by side on the two cores
#   of the Xeon Skylake-SP: the scene and cache tests ran in the same time with the rest at -O0 (184 s
#   against 180 s, 92 s against 92 s), engine_tests did not (tests/CMakeLists.txt).
if(SHEARBOX_SANITIZE OR SHEARBOX_TSAN)
  target_compile_options(shearbox_flags INTERFACE -g1
                         $<IF:$<BOOL:$<TARGET_PROPERTY:SHEARBOX_HOT>>,-O2,-O0>)
endif()

# Unity builds for the targets whose compile time is the headers' (cpp-httplib, nlohmann-json,
# spdlog, doctest), not their own code: each source re-parsed them and re-instantiated the same
# json templates. Batches of 6, so the service's sources make several jobs for the two cores.
# Measured on the Xeon Skylake-SP, Release, when the service had 12 sources: 79 CPU-s as two unity
# files against ~140 CPU-s one by one. Not for the engine or the analyses: their files are few and their own
# code is the compile time, and the engine's object code stays as it was measured. Off with
# -DSHEARBOX_UNITY=OFF (for editing one service file and rebuilding only it).
function(shearbox_unity target)
  if(SHEARBOX_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
  endif()
endfunction()

add_subdirectory(engine)
add_subdirectory(analysis)
add_subdirectory(api)
add_subdirectory(plots)
add_subdirectory(server)

add_executable(shearbox cli/main.cpp cli/cli_common.cpp cli/run_command.cpp cli/series_command.cpp
               cli/export_command.cpp cli/serve_command.cpp)
target_link_libraries(shearbox PRIVATE shearbox_api shearbox_plots shearbox_server shearbox_flags)
target_compile_definitions(shearbox PRIVATE SHEARBOX_VERSION="${PROJECT_VERSION}")
shearbox_unity(shearbox)

if(SHEARBOX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHEARBOX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
