# dock6d: mission executive for autonomous 6D docking of modular robots.
# One library per folder; the arrows between them are in ../shared/DESIGN.md
# and enforced by tests/architecture_test.
cmake_minimum_required(VERSION 3.25)
project(dock6d VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

option(DOCK6D_FUZZ "Build the libFuzzer targets (needs clang)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio imgcodecs calib3d)
find_package(Ceres REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)

# dock6d_library(NAME DIR [RECURSE] [EXCLUDE dir...] DEPS ...): every .cpp
# under DIR (not under the excluded sub-folders) becomes library NAME.
function(dock6d_library name dir)
  cmake_parse_arguments(L "RECURSE" "" "EXCLUDE;DEPS" ${ARGN})
  if(L_RECURSE)
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  else()
    file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  endif()
  foreach(ex IN LISTS L_EXCLUDE)
    list(FILTER srcs EXCLUDE REGEX "^${CMAKE_SOURCE_DIR}/${dir}/${ex}/")
  endforeach()
  list(FILTER srcs EXCLUDE REGEX "_fuzz\\.cpp$")
  if(NOT srcs)
    message(FATAL_ERROR "dock6d_library(${name}): no sources under ${dir}")
  endif()
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${L_DEPS})
endfunction()

dock6d_library(dock6d_executive executive RECURSE
  DEPS yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)
dock6d_library(dock6d_world world RECURSE EXCLUDE sim hardware
  DEPS Eigen3::Eigen yaml-cpp fmt::fmt)
dock6d_library(dock6d_sim world/sim RECURSE
  DEPS dock6d_world PkgConfig::ODE PkgConfig::APRILTAG ${OpenCV_LIBS})
# world/hardware: the module bus, Dynamixel servos and the camera over
# standalone Asio (header-only, Debian libasio-dev) and OpenCV's videoio.
find_package(Threads REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
dock6d_library(dock6d_hardware world/hardware RECURSE
  DEPS dock6d_world Threads::Threads ${OpenCV_LIBS})
target_include_directories(dock6d_hardware PUBLIC ${ASIO_INCLUDE_DIR})
target_compile_definitions(dock6d_hardware PUBLIC ASIO_STANDALONE ASIO_NO_DEPRECATED)
dock6d_library(dock6d_vision skills/vision RECURSE
  DEPS dock6d_world PkgConfig::APRILTAG ${OpenCV_LIBS})
dock6d_library(dock6d_skills skills RECURSE EXCLUDE vision
  DEPS dock6d_executive dock6d_world dock6d_vision)
if(EXISTS ${CMAKE_SOURCE_DIR}/calibration)
  dock6d_library(dock6d_calibration calibration RECURSE
    DEPS dock6d_world dock6d_vision Ceres::ceres)
endif()
# app/: the application layer under the command line (mission runs,
# scenarios, faults, batches, the evaluator, results files). The KDL peer is
# only for benchmarks and comparison.
dock6d_library(dock6d_app app RECURSE
  DEPS dock6d_skills dock6d_sim dock6d_hardware $<TARGET_NAME_IF_EXISTS:dock6d_calibration>
       ${orocos_kdl_LIBRARIES} CLI11::CLI11 spdlog::spdlog benchmark::benchmark)
target_include_directories(dock6d_app PUBLIC ${orocos_kdl_INCLUDE_DIRS})
# The replay viewer's page files, embedded in the binary at build time
# (app/replay/web_assets.hpp), so an installed dock6d writes pages without
# the source tree.
file(GLOB replay_web_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/replay/web/*)
list(SORT replay_web_files)
set(replay_web_cpp ${CMAKE_BINARY_DIR}/generated/app/replay/web_assets.cpp)
add_custom_command(OUTPUT ${replay_web_cpp}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${replay_web_files}" -DOUT=${replay_web_cpp}
          -P ${CMAKE_SOURCE_DIR}/app/replay/embed_web.cmake
  DEPENDS ${replay_web_files} ${CMAKE_SOURCE_DIR}/app/replay/embed_web.cmake
  COMMENT "Embedding app/replay/web/ in dock6d" VERBATIM)
target_sources(dock6d_app PRIVATE ${replay_web_cpp})
# What a results folder records about the build (app/provenance.cpp only, so
# a new commit recompiles one file): the version, the git commit at configure
# time ("unknown" outside a git checkout), the build type and the source
# data folder (missions/) that defaults resolve from.
set(DOCK6D_GIT_COMMIT unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE git_commit
    RESULT_VARIABLE git_rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(git_rc EQUAL 0 AND git_commit)
    set(DOCK6D_GIT_COMMIT ${git_commit})
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir
      WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE git_dir
      OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    # Configure again when HEAD moves (a commit, a checkout).
    if(EXISTS ${git_dir}/logs/HEAD)
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${git_dir}/logs/HEAD)
    endif()
  endif()
endif()
set_source_files_properties(${CMAKE_SOURCE_DIR}/app/provenance.cpp PROPERTIES
  COMPILE_DEFINITIONS
  "DOCK6D_VERSION=\"${PROJECT_VERSION}\";DOCK6D_GIT_COMMIT=\"${DOCK6D_GIT_COMMIT}\";DOCK6D_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";DOCK6D_SOURCE_DATA_DIR=\"${CMAKE_SOURCE_DIR}/missions\"")
# The files that find data in the source tree: the default chain data and
# world file.
set_source_files_properties(
  ${CMAKE_SOURCE_DIR}/world/model/chain_io.cpp ${CMAKE_SOURCE_DIR}/world/sim/world_options.cpp
  PROPERTIES COMPILE_DEFINITIONS DOCK6D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The dock6d command: every tools/cli/*.cpp registers its own sub-command.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/cli/*.cpp)
add_executable(dock6d ${cli_srcs})
target_link_libraries(dock6d PRIVATE dock6d_app)

# `cmake --install build --prefix P`: P/bin/dock6d and its data where
# app/provenance.cpp's data_dir() looks for it (P/share/dock6d/missions, the
# model files the worlds name in P/share/dock6d/world/data).
install(TARGETS dock6d RUNTIME DESTINATION bin)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/missions/ DESTINATION share/dock6d/missions)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/world/data/ DESTINATION share/dock6d/world/data)

enable_testing()
add_subdirectory(tests)
