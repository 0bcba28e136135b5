cmake_minimum_required(VERSION 3.22)
# C is enabled on purpose: PCL's VTK on Debian 12 references MPI::MPI_C, which only exists
# when the C language is on and MPI was found with its C component before PCL.
project(voxmatch VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Multi-perspective positive mining for robot camera logs")

option(VOXMATCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VOXMATCH_BUILD_BENCHMARKS "Build the Google Benchmark kernels" OFF)
option(VOXMATCH_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VOXMATCH_FUZZ "Build the readers' libFuzzer targets (clang; see scripts/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The six core dependencies are found from the start so the environment is fixed; each is
# linked only where it is used.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d imgproc imgcodecs)
find_package(octomap REQUIRED)
# MPI (Open MPI, libopenmpi-dev) runs mine, evaluate, compare and calibrate across processes
# (docs/scale-out.md).
# Debian 12's PCL needs MPI's C component found before it; a build without MPI still runs
# every command in one process.
option(VOXMATCH_MPI "Scale out under mpirun/srun with MPI when it is found" ON)
find_package(MPI COMPONENTS C)
if(VOXMATCH_MPI AND MPI_C_FOUND)
  set(VOXMATCH_HAVE_MPI ON)
  message(STATUS "voxmatch: MPI ${MPI_C_VERSION} found: mine, evaluate, compare and calibrate scale out under mpirun")
else()
  set(VOXMATCH_HAVE_MPI OFF)
  if(MPI_C_FOUND)
    set(VOXMATCH_MPI_HINT "configure with -DVOXMATCH_MPI=ON to scale out")
  else()
    set(VOXMATCH_MPI_HINT "install libopenmpi-dev (and openmpi-bin) to scale out")
  endif()
  message(STATUS "voxmatch: built without MPI (VOXMATCH_MPI=${VOXMATCH_MPI}, MPI found: "
                 "${MPI_C_FOUND}): every command runs in one process; ${VOXMATCH_MPI_HINT}")
endif()
find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(TBB REQUIRED)
find_package(PNG REQUIRED)
find_package(Boost 1.74 REQUIRED)
# PLplot (libplplot-dev) for charts. Debian's CMake package for it refers to bindings packaged
# separately (Tcl, Qt, …) and fails to load without them, so it is found by its pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOTCXX REQUIRED IMPORTED_TARGET plplot-c++)
# libtorch (libtorch-dev: PyTorch 1.13, CPU) for self-supervised learning: module ssl only.
find_package(Torch REQUIRED)

set(VOXMATCH_WARNINGS -Wall -Wextra -Wpedantic)

# ASan + UBSan for every target (the test suite's sanitizer configuration, run by .ci/run).
# -O1 keeps the build and the tests quick; assertions stay on; any report aborts the process.
if(VOXMATCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -O1 -UNDEBUG)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VOXMATCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VOXMATCH_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -O1 -UNDEBUG)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
add_subdirectory(apps)

if(VOXMATCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(VOXMATCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

if(VOXMATCH_FUZZ)
  add_subdirectory(fuzz)
endif()

# --- install: a CMake package usable with find_package(voxmatch) ---------------------------
install(DIRECTORY include/voxmatch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY calib/ DESTINATION ${CMAKE_INSTALL_DATADIR}/voxmatch/calib)
install(EXPORT voxmatchTargets NAMESPACE voxmatch::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxmatch)
configure_package_config_file(cmake/voxmatchConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/voxmatchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxmatch)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/voxmatchConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/voxmatchConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/voxmatchConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/voxmatch)
