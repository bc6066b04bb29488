cmake_minimum_required(VERSION 3.25)
project(tipflow VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)
# GCC 12 reports a false "dangling pointer" inside yaml-cpp's Node::operator[]
# (a known yaml-cpp 0.7 / GCC 12 interaction), in every file that indexes a node.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  add_compile_options(-Wno-dangling-pointer)
endif()

# Build-tree layout mirrors the install layout, so the runtime finds its
# component libraries relative to its own executable with no environment.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(TIPFLOW_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/tipflow)
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)

include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui)
find_package(yaml-cpp REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem program_options)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(Threads REQUIRED)

# shared/ lies beside the repository (on developers' machines and in CI); its
# sample sequence is test data that the project did not make.
set(TIPFLOW_SAMPLE_SEQUENCE_DIR "${PROJECT_SOURCE_DIR}/../shared/samples/brush-320x240" CACHE PATH
    "The shared sample sequence (shared/samples/brush-320x240) read by tests")

include(CTest)
include(Catch)
include(framework/cmake/tipflow.cmake)

add_subdirectory(tests)
add_subdirectory(framework)
add_subdirectory(hal)
add_subdirectory(components)
add_subdirectory(plugins)
add_subdirectory(bench)
# The command-line tool last: it links the libraries of every package.
add_subdirectory(framework/cli)
