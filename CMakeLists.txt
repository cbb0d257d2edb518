cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK links VTK::mpi, whose interface needs MPI::MPI_C.
project(MicroDome VERSION 0.1.0 DESCRIPTION "Microscale reflectance and normals studio" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MICRODOME_WERROR "Treat warnings in MicroDome's own code as errors" ON)
option(MICRODOME_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MICRODOME_BUILD_GUI "Build the widgets and the studio (Qt6 Widgets + VTK)" ON)
option(MICRODOME_BUILD_TESTS "Build the test suite" ON)
option(MICRODOME_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz, its own build-fuzz folder)" OFF)
# Developer aid: a list of area folders (e.g. "core/util;core/session;tests/session") to configure
# alone, leaving out every other area and the executables. Empty (the default) builds everything.
set(MICRODOME_ONLY "" CACHE STRING "Configure only these area folders (developer aid)")

# The instruction set. "auto" (the default) builds for x86-64-v3 (AVX2, FMA: the fit takes 17-23 %
# less time, docs/benchmarks.md) when the building machine runs such code, else for Debian's baseline
# x86-64. A build that must run on other machines (a package) sets "baseline"; any other value is
# passed as -march (e.g. "native").
set(MICRODOME_ARCH "auto" CACHE STRING "Instruction set: auto, baseline, or a -march value")
set(MICRODOME_MARCH "")
if(MICRODOME_ARCH STREQUAL "auto")
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT CMAKE_CROSSCOMPILING)
    include(CheckCXXSourceRuns)
    set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
    check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"x86-64-v3\") ? 0 : 1; }"
                          MICRODOME_HOST_RUNS_X86_64_V3)
    unset(CMAKE_REQUIRED_FLAGS)
    if(MICRODOME_HOST_RUNS_X86_64_V3)
      set(MICRODOME_MARCH "x86-64-v3")
    endif()
  endif()
elseif(NOT MICRODOME_ARCH STREQUAL "baseline")
  set(MICRODOME_MARCH "${MICRODOME_ARCH}")
endif()
if(MICRODOME_MARCH)
  add_compile_options(-march=${MICRODOME_MARCH})
  message(STATUS "MicroDome: building for -march=${MICRODOME_MARCH} (MICRODOME_ARCH=${MICRODOME_ARCH})")
else()
  message(STATUS "MicroDome: building for the compiler's baseline instruction set (MICRODOME_ARCH=${MICRODOME_ARCH})")
endif()

if(MICRODOME_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (all Debian 12 packages; list in packaging/debian-packages.txt) ----
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video)  # never highgui: it is built against Qt5
find_package(Ceres REQUIRED)
# Debian's Ceres::ceres imports the static libceres.a. Its objects carry their own out-of-line
# copies of Eigen's inline allocation functions, compiled for baseline x86-64 without sanitizers,
# and the linker may keep those copies for our code too. A TU of ours that Eigen configures
# differently (AddressSanitizer, or AVX's 32-byte alignment: MICRODOME_ARCH) then frees with
# handmade_aligned_free a block that plain malloc returned: the sanitizer build's fit aborted in
# solveBases, and a -march=x86-64-v3 build crashed in setFromTriplets. The shared library keeps
# Ceres's copies (and their symbols) to itself.
get_target_property(_ceres_location Ceres::ceres IMPORTED_LOCATION_RELEASE)
if(_ceres_location MATCHES "\\.a$")
  string(REGEX REPLACE "\\.a$" ".so" _ceres_shared "${_ceres_location}")
  if(EXISTS "${_ceres_shared}")
    set_target_properties(Ceres::ceres PROPERTIES IMPORTED_LOCATION_RELEASE "${_ceres_shared}")
  endif()
endif()
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Qt6 REQUIRED COMPONENTS Core SerialPort Concurrent Test)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
if(MICRODOME_BUILD_GUI)
  find_package(Qt6 REQUIRED COMPONENTS Gui Widgets OpenGL OpenGLWidgets LinguistTools)
  find_package(MPI REQUIRED COMPONENTS C)
  find_package(VTK REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonColor CommonExecutionModel
    FiltersCore FiltersGeneral FiltersGeometry FiltersSources
    RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
    RenderingContext2D RenderingContextOpenGL2 InteractionStyle ChartsCore ViewsContext2D)
endif()
if(MICRODOME_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
find_package(benchmark REQUIRED)

# ---- distributed processing: `mpirun -n N microdome mosaic fit M` (docs/mosaic-fit.md) ----
# On by default when Open MPI's C++ bindings are found (Debian's libopenmpi-dev); the build works
# either way. Only app/cli links MPI (app/cli/mpi/); core knows the svbrdf::Reducer interface.
find_package(MPI QUIET COMPONENTS CXX)
set(_microdome_mpi_default OFF)
if(MPI_CXX_FOUND)
  include(CheckCXXSymbolExists)
  set(CMAKE_REQUIRED_LIBRARIES MPI::MPI_CXX)
  check_cxx_symbol_exists(OMPI_MAJOR_VERSION mpi.h MICRODOME_HAVE_OPEN_MPI)  # Open MPI's mpi.h defines it
  unset(CMAKE_REQUIRED_LIBRARIES)
  if(MICRODOME_HAVE_OPEN_MPI)
    set(_microdome_mpi_default ON)
  endif()
endif()
option(MICRODOME_MPI "Build the distributed mosaic fit with Open MPI" ${_microdome_mpi_default})
if(MICRODOME_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
message(STATUS "MicroDome: MICRODOME_MPI=${MICRODOME_MPI} (Open MPI found: ${_microdome_mpi_default})")

set(CMAKE_AUTOMOC OFF)

# Warnings for our own targets. Third-party headers come in as SYSTEM includes through imported targets.
function(microdome_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
    # GCC 12 reports false -Wrestrict on std::string concatenation at -O3 (GCC bug 105329).
    -Wno-restrict)
  if(MICRODOME_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(MICRODOME_SANITIZE)
    # The sanitizers' instrumentation makes GCC 12 report false maybe-uninitialized warnings inside
    # libstdc++ (std::regex, std::function).
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()

# microdome_area_library(NAME <name> [QT] SOURCES ... DEPENDS ...)
# A library for one area of a module (core/sim, devices/camera, ...). The module's umbrella target
# (microdome_core, microdome_devices, microdome_widgets) links every area registered with it.
function(microdome_area_library module area)
  cmake_parse_arguments(A "QT" "" "SOURCES;DEPENDS" ${ARGN})
  set(target ${module}_${area})
  add_library(${target} STATIC ${A_SOURCES})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(${target} PUBLIC ${A_DEPENDS})
  if(A_QT)
    set_target_properties(${target} PROPERTIES AUTOMOC ON)
  endif()
  microdome_target_warnings(${target})
  set_property(GLOBAL APPEND PROPERTY ${module}_AREAS ${target})
endfunction()

# Version header shared by everything.
configure_file(core/util/version.hpp.in ${PROJECT_BINARY_DIR}/generated/microdome/version.hpp @ONLY)

# Adds every sub-folder of `dir` that has a CMakeLists.txt, so areas can be added without editing
# a shared file.
macro(microdome_add_subdirs dir)
  file(GLOB _children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${dir} CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*/CMakeLists.txt)
  list(SORT _children)
  foreach(_c ${_children})
    get_filename_component(_d ${_c} DIRECTORY)
    file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/${_d})
    if(MICRODOME_ONLY AND NOT _rel IN_LIST MICRODOME_ONLY)
      continue()
    endif()
    add_subdirectory(${dir}/${_d})
  endforeach()
endmacro()

enable_testing()
add_subdirectory(core)
add_subdirectory(devices)
if(MICRODOME_BUILD_GUI)
  add_subdirectory(widgets)
endif()
if(NOT MICRODOME_ONLY)
  add_subdirectory(app)
  include(cmake/Packaging.cmake)  # install rules for the desktop, the man page; CPack's .deb
endif()
if(MICRODOME_BUILD_TESTS)
  add_subdirectory(tests)
endif()
