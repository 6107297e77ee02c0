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

option(DAYBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DAYBAKE_WERROR "Treat warnings as errors" OFF)

# No -ffast-math anywhere: the precision policy (README, "Limits and edge cases") relies on IEEE
# semantics for NaN holes, infinities and the exact reference tracer.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(DAYBAKE_WERROR)
  add_compile_options(-Werror)
endif()
if(DAYBAKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C CXX)
# Debian 12's OpenImageIOConfig.cmake lists /usr/include/opencv4 (absent without libopencv-dev)
# among its include paths, which CMake rejects; its pkg-config file is correct.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# GDAL reads and writes georeferenced rasters (its CMake config package, GDAL::GDAL).
find_package(GDAL CONFIG REQUIRED)

set(DAYBAKE_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the real DEMs used by tests and benchmarks (tests skip when absent)")

# One static library per pipeline stage, so a stage and its tests build on their own.
function(daybake_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS
       "${CMAKE_SOURCE_DIR}/src/${name}/*.c" "${CMAKE_SOURCE_DIR}/src/${name}/*.cpp")
  add_library(daybake_${name} STATIC ${_src})
  target_include_directories(daybake_${name} PUBLIC "${CMAKE_SOURCE_DIR}/include" "${CMAKE_SOURCE_DIR}/src")
  target_link_libraries(daybake_${name} PUBLIC ${ARG_DEPS} OpenMP::OpenMP_C m)
  target_compile_definitions(daybake_${name} PRIVATE
    DAYBAKE_VERSION_STRING="${PROJECT_VERSION}"
    DAYBAKE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    DAYBAKE_INSTALL_DATADIR="${CMAKE_INSTALL_PREFIX}/share/daybake")
endfunction()

daybake_stage(core)
daybake_stage(sun DEPS daybake_core)
daybake_stage(terrain DEPS daybake_core PkgConfig::OIIO GDAL::GDAL)
daybake_stage(trace DEPS daybake_terrain daybake_core)
daybake_stage(color DEPS daybake_core PkgConfig::OCIO)
daybake_stage(encode DEPS daybake_color daybake_core PkgConfig::OIIO PkgConfig::FFMPEG PkgConfig::XXHASH GDAL::GDAL)
daybake_stage(scene DEPS daybake_encode daybake_trace daybake_sun daybake_terrain daybake_color daybake_core PkgConfig::INIH)
target_link_libraries(daybake_color PUBLIC OpenMP::OpenMP_CXX)

# The built-in default scene is presets/default.ini compiled in, so `daybake bake` with no preset
# and the shipped file can never disagree.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/presets/default.ini")
file(READ "${CMAKE_SOURCE_DIR}/presets/default.ini" _default_ini)
string(REPLACE "\\" "\\\\" _default_ini "${_default_ini}")
string(REPLACE "\"" "\\\"" _default_ini "${_default_ini}")
string(REPLACE "\n" "\\n\"\n  \"" _default_ini "${_default_ini}")
file(WRITE "${CMAKE_BINARY_DIR}/generated/scene/default_scene.h.in"
  "/* Generated from presets/default.ini by CMake: do not edit. */\n"
  "static const char daybake_default_scene_ini[] =\n  \"${_default_ini}\";\n")
configure_file("${CMAKE_BINARY_DIR}/generated/scene/default_scene.h.in"
               "${CMAKE_BINARY_DIR}/generated/scene/default_scene.h" COPYONLY)
target_include_directories(daybake_scene PRIVATE "${CMAKE_BINARY_DIR}/generated")

target_link_libraries(daybake_terrain PUBLIC OpenMP::OpenMP_CXX)

# The whole library as one archive for users of the C API.
add_library(daybake INTERFACE)
target_link_libraries(daybake INTERFACE daybake_scene)

# The CLI: its commands as a library (so that tests/cli can link them), main.c as the program.
file(GLOB _cli_src CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src/cli/*.c")
list(REMOVE_ITEM _cli_src "${CMAKE_SOURCE_DIR}/src/cli/main.c")
add_library(daybake_clicmd STATIC ${_cli_src})
target_link_libraries(daybake_clicmd PUBLIC daybake_scene)
target_compile_definitions(daybake_clicmd PRIVATE DAYBAKE_VERSION_STRING="${PROJECT_VERSION}" DAYBAKE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(daybake_cli "${CMAKE_SOURCE_DIR}/src/cli/main.c")
set_target_properties(daybake_cli PROPERTIES OUTPUT_NAME daybake RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_link_libraries(daybake_cli PRIVATE daybake_clicmd)
target_compile_definitions(daybake_cli PRIVATE DAYBAKE_VERSION_STRING="${PROJECT_VERSION}" DAYBAKE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

install(TARGETS daybake_cli RUNTIME DESTINATION bin)
install(DIRECTORY presets/ DESTINATION share/daybake/presets)
install(DIRECTORY include/daybake DESTINATION include)

enable_testing()
add_subdirectory(tests)
