cmake_minimum_required(VERSION 3.16)
project(Equilibria VERSION 0.1.0 LANGUAGES CXX)

# Equilibria: learning static stimulation policies for redundant musculoskeletal systems
# (after Driess et al., ICRA 2018). GPL-3.0-or-later.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EQ_BUILD_GUI "Build the Qt Widgets workbench" ON)
option(EQ_BUILD_TESTS "Build the tests (Qt Test + CTest)" ON)
option(EQ_BUILD_BENCH "Build the benchmarks in tests/bench" ON)
option(EQ_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(EQ_NATIVE_ISA "Compile for x86-64-v3 (AVX2 + FMA); off for older CPUs" ON)

if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # -O2 -march=x86-64-v3 is the portable fast choice for these machines (BUILD-NOTES.md).
  set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
endif()
if(EQ_NATIVE_ISA AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v3)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# One arithmetic with and without -march=x86-64-v3 (issue 17). GCC's C++ default,
# -ffp-contract=fast, fuses a * b + c into an FMA wherever the ISA has one (26 FMAs in
# haeufle_mtu.cpp with x86-64-v3, none without), and Eigen's own SIMD kernels sum products and
# reductions in packets of the build's width (2 doubles with SSE2, 4 with AVX) with its FMA, so
# the two builds rounded the plant, the SQP and the evaluations differently. Neither is on:
# a * b + c rounds twice unless the code writes std::fma, and Eigen runs its scalar loops (the
# compiler may still vectorise elementwise loops, which changes no bit; the training kernels and
# the network evaluation have their own fixed-order SIMD code). Global: Eigen's vectorisation
# must be the same in every translation unit (it changes the alignment of its objects).
# (app/CMakeLists.txt records these in every manifest's program.flags)
set(EQ_ARITHMETIC_OPTIONS -ffp-contract=off -DEIGEN_DONT_VECTORIZE)
add_compile_options(${EQ_ARITHMETIC_OPTIONS})
if(EQ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(SUNDIALS REQUIRED)
# Widgets and QCustomPlot are needed by the figures command even without the GUI
find_package(Qt5 REQUIRED COMPONENTS Core Network Concurrent Gui Widgets PrintSupport)
find_package(QCustomPlot REQUIRED)
if(EQ_BUILD_TESTS)
  find_package(Qt5 REQUIRED COMPONENTS Test)
  enable_testing()
endif()

add_subdirectory(core/base)
add_subdirectory(core/muscle)
add_subdirectory(core/plant)
add_subdirectory(core/learn)
add_subdirectory(core/eval)
add_subdirectory(core/project)
add_subdirectory(core/run)
add_subdirectory(core/session)
if(EQ_BUILD_GUI)
  add_subdirectory(widgets)
endif()
add_subdirectory(app)
if(EQ_BUILD_TESTS)
  add_subdirectory(tests)
endif()
