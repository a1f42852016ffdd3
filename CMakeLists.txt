cmake_minimum_required(VERSION 3.24)
project(gasgrain LANGUAGES CXX)

option(GASGRAIN_PYTHON "Build the pybind11 module dem_core._core" ON)
option(GASGRAIN_TESTS "Build the C++ unit tests (ctest)" OFF)
# The wheel is built on the machine that runs it (make setup), so tune for it.
option(GASGRAIN_NATIVE "Compile with -march=native" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(dem_core_lib STATIC
  dem_core/src/cell_locator.cpp
  dem_core/src/contact_damping.cpp
  dem_core/src/contact_materials.cpp
  dem_core/src/particles.cpp
  dem_core/src/neighbor_list.cpp
  dem_core/src/walls.cpp
  dem_core/src/system.cpp
  dem_core/src/system_diagnostics.cpp
  dem_core/src/system_forces.cpp
  dem_core/src/system_gas.cpp
  dem_core/src/system_handover.cpp
  dem_core/src/system_history.cpp)
# The contact kernels fuse products into sums only where they say so (std::fma): the
# same rounding in every build (dem_core/include/dem_core/contact/geometry.hpp). Neither
# errno nor trapping is needed: the branch-free kernels compute the case a select
# discards (possibly inf or NaN), and GCC then vectorises them, sqrt included.
set_source_files_properties(dem_core/src/system_forces.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
target_include_directories(dem_core_lib PUBLIC dem_core/include)
target_link_libraries(dem_core_lib PUBLIC Eigen3::Eigen)
target_compile_options(dem_core_lib PUBLIC -Wall -Wextra -Wpedantic
  $<$<CONFIG:Release>:-O3>)
if(GASGRAIN_NATIVE)
  target_compile_options(dem_core_lib PUBLIC -march=native)
endif()

if(GASGRAIN_PYTHON)
  find_package(Python 3.12 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    dem_core/bindings/cell_locator.cpp
    dem_core/bindings/module.cpp
    dem_core/bindings/particles.cpp
    dem_core/bindings/contact.cpp
    dem_core/bindings/walls.cpp
    dem_core/bindings/system.cpp)
  target_link_libraries(_core PRIVATE dem_core_lib)
  install(TARGETS _core DESTINATION dem_core)
endif()

if(GASGRAIN_TESTS)
  enable_testing()
  add_executable(test_dem_core tests/cpp/test_dem_core.cpp)
  target_link_libraries(test_dem_core PRIVATE dem_core_lib)
  add_test(NAME dem_core COMMAND test_dem_core)
endif()
