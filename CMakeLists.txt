cmake_minimum_required(VERSION 3.22)
project(daybake VERSION 0.1.0 LANGUAGES C CXX)

# The library is C11; the two adapters for C++-only libraries (OpenImageIO, OpenColorIO) are C++17.
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(DAYBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# A project that includes daybake with add_subdirectory gets the library, not our tests.
option(DAYBAKE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(DAYBAKE_WERROR "Treat warnings as errors" OFF)
option(DAYBAKE_UBSAN "Build with clang's UndefinedBehaviorSanitizer, float-cast-overflow included (clang only)" OFF)
option(DAYBAKE_FUZZ "Build the libFuzzer targets of tests/fuzz, everything under ASan + UBSan (clang only)" OFF)

# No -ffast-math anywhere: the precision policy (README, "Limits and edge cases") relies on IEEE
# semantics for NaN holes, infinities and the exact reference tracer.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# A function used without its declaration (a missing feature-test macro) returns int: a pointer
# through it is cut to 32 bits. Never a warning only.
add_compile_options($<$<COMPILE_LANGUAGE:C>:-Werror=implicit-function-declaration> $<$<COMPILE_LANGUAGE:C>:-Werror=int-conversion>)
if(DAYBAKE_WERROR)
  add_compile_options(-Werror)
endif()
if(DAYBAKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# gcc's -fsanitize=undefined has no float-cast-overflow (a double outside an int's range converted
# to it), which parsers of untrusted numbers must not do; clang checks it.
if((DAYBAKE_UBSAN OR DAYBAKE_FUZZ) AND NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DAYBAKE_UBSAN and DAYBAKE_FUZZ need clang: CC=clang CXX=clang++")
endif()
if(DAYBAKE_UBSAN)
  add_compile_options(-fsanitize=undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=undefined,float-cast-overflow)
endif()
if(DAYBAKE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C CXX)
find_package(Threads REQUIRED)
# Debian 12's OpenImageIOConfig.cmake lists /usr/include/opencv4 (absent without libopencv-dev)
# among its include paths, which CMake rejects; its pkg-config file is correct.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# OpenEXR's C core reads EXR headers before OIIO opens them (src/core/exr_check.c).
pkg_check_modules(EXR REQUIRED IMPORTED_TARGET OpenEXR)
# libpng checks PNG files with an error handler of daybake's own (src/core/png_check.c).
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
# GDAL reads and writes georeferenced rasters (its CMake config package, GDAL::GDAL).
find_package(GDAL CONFIG REQUIRED)

set(DAYBAKE_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the real DEMs used by tests and benchmarks (tests skip when absent)")

# The version header, generated from project(VERSION) and installed with the public headers.
configure_file(cmake/version.h.in "${PROJECT_BINARY_DIR}/include/daybake/version.h" @ONLY)

# Shipped data is looked up relative to the module at run time (src/core/datadir.c): these are
# the hops from the library's and the program's install folders to share/daybake.
file(RELATIVE_PATH DAYBAKE_LIBDIR_TO_DATADIR "${CMAKE_INSTALL_FULL_LIBDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/daybake")
file(RELATIVE_PATH DAYBAKE_BINDIR_TO_DATADIR "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/daybake")

# Each pipeline stage compiles once into an object library (PIC, so the same objects serve the
# shared library); a static library per stage wraps them, so a stage and its tests link on their
# own; libdaybake (shared and static) is all the stages' objects together.
set(DAYBAKE_STAGES "")
function(daybake_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS;PACKAGES" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS
       "${PROJECT_SOURCE_DIR}/src/${name}/*.c" "${PROJECT_SOURCE_DIR}/src/${name}/*.cpp")
  add_library(daybake_${name}_obj OBJECT ${_src})
  set_target_properties(daybake_${name}_obj PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(daybake_${name}_obj PUBLIC
    "${PROJECT_SOURCE_DIR}/include" "${PROJECT_BINARY_DIR}/include" "${PROJECT_SOURCE_DIR}/src")
  target_link_libraries(daybake_${name}_obj PUBLIC ${ARG_PACKAGES} OpenMP::OpenMP_C Threads::Threads m)
  target_compile_definitions(daybake_${name}_obj PRIVATE
    DAYBAKE_VERSION_STRING="${PROJECT_VERSION}"
    DAYBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DAYBAKE_BUILD_DIR="${PROJECT_BINARY_DIR}"
    DAYBAKE_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/daybake"
    DAYBAKE_LIBDIR_TO_DATADIR="${DAYBAKE_LIBDIR_TO_DATADIR}"
    DAYBAKE_BINDIR_TO_DATADIR="${DAYBAKE_BINDIR_TO_DATADIR}")
  add_library(daybake_${name} STATIC)
  target_link_libraries(daybake_${name} PUBLIC daybake_${name}_obj ${ARG_DEPS} ${ARG_PACKAGES})
  set(DAYBAKE_STAGES ${DAYBAKE_STAGES} ${name} PARENT_SCOPE)
endfunction()

# core holds the pre-checks of untrusted files shared by stages; its TIFF block check reads the
# blocks through GDAL (src/core/tiff_check.c).
daybake_stage(core PACKAGES PkgConfig::EXR PkgConfig::PNG GDAL::GDAL)
daybake_stage(sun DEPS daybake_core)
daybake_stage(terrain DEPS daybake_core PACKAGES PkgConfig::OIIO GDAL::GDAL OpenMP::OpenMP_CXX)
daybake_stage(trace DEPS daybake_terrain daybake_core)
daybake_stage(color DEPS daybake_core PACKAGES PkgConfig::OCIO OpenMP::OpenMP_CXX)
daybake_stage(encode DEPS daybake_manifest daybake_color daybake_core PACKAGES PkgConfig::OIIO PkgConfig::FFMPEG GDAL::GDAL)
# The manifest, frame checksums, verify and their JSON reader. The sinks checksum what they write
# and verify decodes through encode's image reader: the two static libraries name each other.
daybake_stage(manifest DEPS daybake_encode daybake_core PACKAGES PkgConfig::XXHASH)
daybake_stage(scene DEPS daybake_manifest daybake_encode daybake_trace daybake_sun daybake_terrain daybake_color daybake_core PACKAGES PkgConfig::INIH)

# The built-in default scene is presets/default.ini compiled in, so `daybake bake` with no preset
# and the shipped file can never disagree.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/presets/default.ini")
file(READ "${PROJECT_SOURCE_DIR}/presets/default.ini" _default_ini)
string(REPLACE "\\" "\\\\" _default_ini "${_default_ini}")
string(REPLACE "\"" "\\\"" _default_ini "${_default_ini}")
string(REPLACE "\n" "\\n\"\n  \"" _default_ini "${_default_ini}")
file(WRITE "${PROJECT_BINARY_DIR}/generated/scene/default_scene.h.in"
  "/* Generated from presets/default.ini by CMake: do not edit. */\n"
  "static const char daybake_default_scene_ini[] =\n  \"${_default_ini}\";\n")
configure_file("${PROJECT_BINARY_DIR}/generated/scene/default_scene.h.in"
               "${PROJECT_BINARY_DIR}/generated/scene/default_scene.h" COPYONLY)
target_include_directories(daybake_scene_obj PRIVATE "${PROJECT_BINARY_DIR}/generated")


# libdaybake: the public C API (include/daybake/), shared (soname = major version, exports only
# daybake_* through cmake/daybake.map) and static (PIC, for plugins and static programs).
set(_daybake_objects "")
set(_daybake_packages PkgConfig::EXR PkgConfig::PNG PkgConfig::OIIO PkgConfig::OCIO PkgConfig::FFMPEG PkgConfig::INIH PkgConfig::XXHASH GDAL::GDAL
    OpenMP::OpenMP_C OpenMP::OpenMP_CXX Threads::Threads m)
foreach(_stage ${DAYBAKE_STAGES})
  list(APPEND _daybake_objects $<TARGET_OBJECTS:daybake_${_stage}_obj>)
endforeach()
add_library(daybake SHARED ${_daybake_objects})
add_library(daybake_static STATIC ${_daybake_objects})
foreach(_lib daybake daybake_static)
  target_include_directories(${_lib} PUBLIC
    "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include;${PROJECT_BINARY_DIR}/include>"
    "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
endforeach()
target_link_libraries(daybake PRIVATE ${_daybake_packages})
# A C program linking the archive needs the C++ runtime of the two adapters, and OpenMP's C flags
# only (its CXX component cannot be found by a project that enables C alone).
list(REMOVE_ITEM _daybake_packages OpenMP::OpenMP_CXX)
list(APPEND _daybake_packages stdc++)
foreach(_p ${_daybake_packages})
  target_link_libraries(daybake_static INTERFACE $<LINK_ONLY:${_p}>)
endforeach()
set_target_properties(daybake PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS "${PROJECT_SOURCE_DIR}/cmake/daybake.map")
target_link_options(daybake PRIVATE "LINKER:--version-script=${PROJECT_SOURCE_DIR}/cmake/daybake.map")
# Every symbol resolved at link time, except in clang's sanitizer builds, whose runtime only the
# executables carry.
if(NOT (CMAKE_C_COMPILER_ID STREQUAL "Clang" AND (DAYBAKE_SANITIZE OR DAYBAKE_UBSAN OR DAYBAKE_FUZZ)))
  target_link_options(daybake PRIVATE "LINKER:--no-undefined")
endif()
set_target_properties(daybake_static PROPERTIES OUTPUT_NAME daybake)
add_library(daybake::daybake ALIAS daybake)
add_library(daybake::daybake_static ALIAS daybake_static)

# The CLI: its commands as a library (so that tests/cli can link them), main.c as the program.
# It is a program on the public API: it links libdaybake and sees include/daybake only (never
# src/, its own headers by relative name), so a private header cannot creep back into it.
file(GLOB _cli_src CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/src/cli/*.c" "${PROJECT_SOURCE_DIR}/src/cli/*.cpp")
list(REMOVE_ITEM _cli_src "${PROJECT_SOURCE_DIR}/src/cli/main.c")
add_library(daybake_clicmd STATIC ${_cli_src})
# OpenImageIO for the bench plot's canvas (plot_canvas.cpp), OpenMP for the bench's timers.
target_link_libraries(daybake_clicmd PUBLIC daybake_static PRIVATE PkgConfig::OIIO OpenMP::OpenMP_C)
add_executable(daybake_cli "${PROJECT_SOURCE_DIR}/src/cli/main.c")
set_target_properties(daybake_cli PROPERTIES OUTPUT_NAME daybake RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
target_link_libraries(daybake_cli PRIVATE daybake_clicmd)

install(TARGETS daybake_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS daybake daybake_static EXPORT daybakeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY presets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/daybake/presets)
install(DIRECTORY include/daybake DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES "${PROJECT_BINARY_DIR}/include/daybake/version.h" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/daybake)
install(EXPORT daybakeTargets NAMESPACE daybake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/daybake)
configure_package_config_file(cmake/daybakeConfig.cmake.in "${PROJECT_BINARY_DIR}/daybakeConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/daybake)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/daybakeConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/daybakeConfig.cmake" "${PROJECT_BINARY_DIR}/daybakeConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/daybake)
# daybake.pc finds its prefix from its own folder (${pcfiledir}), so a moved prefix still works.
file(RELATIVE_PATH DAYBAKE_PC_TO_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" DAYBAKE_PC_TO_PREFIX "${DAYBAKE_PC_TO_PREFIX}")
configure_file(cmake/daybake.pc.in "${PROJECT_BINARY_DIR}/daybake.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/daybake.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(DAYBAKE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(DAYBAKE_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
endif()
