cmake_minimum_required(VERSION 3.25)
project(dpstream VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DP_WERROR "Treat warnings as errors" ON)
option(DP_FUZZ "Build the libFuzzer targets (clang only; see scripts/fuzz)" OFF)
option(DP_BUILD_CLIENT "Build the OpenGL client (dp::render, dpview, dpcompare, dpbench) and its tests" ON)
option(DP_BUILD_TESTS "Build the tests and benchmarks" ON)

add_compile_options(-Wall -Wextra)
if(DP_WERROR)
  add_compile_options(-Werror)
endif()
if(DP_FUZZ)
  # Coverage instrumentation everywhere; the fuzz targets link the libFuzzer main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
if(DP_BUILD_TESTS AND NOT DP_BUILD_CLIENT)
  message(FATAL_ERROR "DP_BUILD_TESTS needs DP_BUILD_CLIENT (the render and client tests); set DP_BUILD_TESTS=OFF")
endif()
if(DP_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  find_package(benchmark CONFIG REQUIRED)
endif()
find_package(zstd CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
# Asio standalone ships no CMake config and no .pc file.
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
add_library(asio INTERFACE)
target_include_directories(asio SYSTEM INTERFACE ${ASIO_INCLUDE_DIR})
target_compile_definitions(asio INTERFACE ASIO_STANDALONE ASIO_NO_DEPRECATED)
target_link_libraries(asio INTERFACE Threads::Threads)

# Installed libraries and headers, exported as dp::NAME for find_package(dpstream).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(DP_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dpstream)
function(dp_install)
  install(TARGETS ${ARGN} EXPORT dpstreamTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# dp::net links Asio privately, so the export carries this interface target.
dp_install(asio)

enable_testing()

add_subdirectory(lib)
add_subdirectory(protocol)
add_subdirectory(server)
add_subdirectory(client/net)
if(DP_BUILD_CLIENT)
  add_subdirectory(client)
endif()
add_subdirectory(tools)
if(DP_BUILD_TESTS)
  add_subdirectory(tests)
endif()

install(EXPORT dpstreamTargets NAMESPACE dp:: DESTINATION ${DP_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/dpstreamConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/dpstreamConfig.cmake
  INSTALL_DESTINATION ${DP_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dpstreamConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dpstreamConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/dpstreamConfigVersion.cmake
  DESTINATION ${DP_CMAKE_INSTALL_DIR})
