cmake_minimum_required(VERSION 3.20)
project(rmx VERSION 0.1.0 LANGUAGES C CXX)   # C is required: idlc emits C99

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(RMX_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(RMX_BUILD_TESTS "Build the unit and integration tests" ON)

add_compile_options(-Wall -Wextra)
if(RMX_WERROR)
  add_compile_options(-Werror)
endif()

find_package(CycloneDDS 0.10 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core ml imgproc imgcodecs features2d)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)

# ccache, when installed, makes rebuilds in several worktrees cheap; it is optional.
find_program(RMX_CCACHE ccache)
if(RMX_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${RMX_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RMX_CCACHE})
endif()

file(READ ${CMAKE_SOURCE_DIR}/config/cyclonedds/loopback.xml RMX_LOOPBACK_XML)
add_subdirectory(idl)
add_subdirectory(lib)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(packaging)

if(RMX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
