# The native core of wbqp: the extension module wbqp._core (nanobind), built by
# scikit-build-core from `pip install .` / `pip install -e .` (see pyproject.toml).
# Facts behind the choices: ../shared/design/native-core.md.
cmake_minimum_required(VERSION 3.18...3.31)
project(wbqp LANGUAGES NONE)

# A clear message when there is no compiler, before CMake's own.
include(CheckLanguage)
check_language(CXX)
if(NOT CMAKE_CXX_COMPILER)
  message(FATAL_ERROR
    "wbqp: no C++ compiler was found. The native core (wbqp._core) is compiled at install time "
    "and needs a C++17 compiler: install one (Debian/Ubuntu: apt-get install g++; or clang++), "
    "or set CXX to its path, then run pip install again.")
endif()
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(WBQP_NATIVE_ARCH "Compile for this machine's CPU (-march=native); off by default: the wheel must run elsewhere" OFF)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT RESULT_VARIABLE _nb)
if(NOT _nb EQUAL 0)
  message(FATAL_ERROR "wbqp: the build needs nanobind (a build requirement in pyproject.toml): pip install nanobind")
endif()
find_package(nanobind CONFIG REQUIRED)

# Eigen (cmeel-eigen) and pinocchio (libpinocchio, the C++ half of the pin wheel) live under
# <site-packages>/cmeel.prefix of the build environment. pinocchio's CMake config asks for
# urdfdom_headers, which no wheel ships, so the include directories and the library are set
# by path instead.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
    "import os, sys; print(next((os.path.join(p, 'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p, 'cmeel.prefix', 'include', 'eigen3'))), ''))"
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE WBQP_CMEEL_PREFIX)
if(NOT WBQP_CMEEL_PREFIX)
  message(FATAL_ERROR "wbqp: Eigen's headers were not found under any <site-packages>/cmeel.prefix/include/eigen3: "
                      "the build requirements (pyproject.toml) include cmeel-eigen")
endif()
find_path(WBQP_PINOCCHIO_INCLUDE pinocchio/config.hpp HINTS "${WBQP_CMEEL_PREFIX}/include" NO_DEFAULT_PATH)
find_library(WBQP_PINOCCHIO_LIBRARY pinocchio_default HINTS "${WBQP_CMEEL_PREFIX}/lib" NO_DEFAULT_PATH)
if(NOT WBQP_PINOCCHIO_INCLUDE OR NOT WBQP_PINOCCHIO_LIBRARY)
  message(FATAL_ERROR "wbqp: pinocchio's C++ headers or libpinocchio_default were not found under ${WBQP_CMEEL_PREFIX}: "
                      "the build requirements (pyproject.toml) include libpinocchio")
endif()
message(STATUS "wbqp: cmeel prefix ${WBQP_CMEEL_PREFIX}")

# Two builds of the same sources: _core for any x86-64 (or any other CPU), and _core_avx2 with
# AVX2 and FMA (x86-64-v3), which wbqp loads when the CPU has them (wbqp/hqp/backends/native.py):
# Eigen's kernels then take 4 doubles a step and fuse multiply and add, 30 % fewer
# instructions per solve. A separate module, not -march=native: the wheel runs anywhere, and
# each module keeps its own Eigen instantiations (nanobind builds with hidden visibility).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" WBQP_HAVE_AVX2_FLAGS)
option(WBQP_AVX2 "Also build wbqp._core_avx2 (AVX2 + FMA), loaded at run time on CPUs that have them" ON)

function(wbqp_core name)
  # NOMINSIZE: nanobind builds with -Os otherwise, 3x slower on pinocchio's algorithms (measured).
  # NB_DOMAIN: each module its own registry of bound types (they bind the same C++ types)
  nanobind_add_module(${name} NOMINSIZE NB_DOMAIN ${name} wbqp/cpp/module.cpp wbqp/cpp/hqp.cpp
                      wbqp/cpp/kinematics.cpp wbqp/cpp/terms.cpp wbqp/cpp/core.cpp)
  target_include_directories(${name} SYSTEM PRIVATE "${WBQP_CMEEL_PREFIX}/include/eigen3" "${WBQP_CMEEL_PREFIX}/include")
  target_compile_definitions(${name} PRIVATE EIGEN_MPL2_ONLY EIGEN_DONT_PARALLELIZE WBQP_MODULE=${name}
                                             WBQP_NATIVE_ARCH=$<BOOL:${WBQP_NATIVE_ARCH}>
                                             WBQP_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
  install(TARGETS ${name} LIBRARY DESTINATION wbqp)
endfunction()

wbqp_core(_core)
if(WBQP_NATIVE_ARCH)
  target_compile_options(_core PRIVATE -march=native)
elseif(WBQP_AVX2 AND WBQP_HAVE_AVX2_FLAGS AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  wbqp_core(_core_avx2)
  target_compile_options(_core_avx2 PRIVATE -mavx2 -mfma)
endif()
# the shipped data: robot descriptions and stack files (see wbqp/_paths.py)
install(DIRECTORY robots/ DESTINATION wbqp/_robots FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(DIRECTORY tasks/ DESTINATION wbqp/_stacks FILES_MATCHING PATTERN "*.yaml")
