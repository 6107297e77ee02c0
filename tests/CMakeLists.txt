# Tests mirror the source tree: tests/<stage>/test_*.c is a unit test linked against that stage's
# library; tests/<stage>/*.sh are end-to-end scripts run against the built `daybake` binary.
# Exit code 77 means "skipped" (e.g. ../shared/data is absent).
set(_stage_libs
  core daybake_core
  sun daybake_sun
  terrain daybake_terrain
  trace daybake_trace
  color daybake_color
  encode daybake_encode
  manifest daybake_manifest
  scene daybake_scene
  cli daybake_clicmd
  fault daybake_scene
  bench daybake_scene
  lib daybake_scene
  cluster daybake_scene)

add_library(daybake_testutil INTERFACE)
target_include_directories(daybake_testutil INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(daybake_testutil INTERFACE
  DAYBAKE_SHARED_DATA="${DAYBAKE_SHARED_DATA}"
  DAYBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DAYBAKE_TEST_TMP="${PROJECT_BINARY_DIR}/test-tmp")
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/test-tmp")

# The install test links an outside program against the built library, which a sanitizer build's
# library cannot serve without that sanitizer's runtime in the program: it skips there.
set(_sanitized 0)
if(DAYBAKE_SANITIZE OR DAYBAKE_UBSAN OR DAYBAKE_FUZZ)
  set(_sanitized 1)
endif()

list(LENGTH _stage_libs _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE 0 ${_last} 2)
  math(EXPR _j "${_i} + 1")
  list(GET _stage_libs ${_i} _stage)
  list(GET _stage_libs ${_j} _lib)
  file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${_stage}/test_*.c")
  foreach(_t ${_tests})
    get_filename_component(_name ${_t} NAME_WE)
    set(_target ${_stage}_${_name})
    add_executable(${_target} ${_t})
    target_link_libraries(${_target} PRIVATE ${_lib} daybake_testutil)
    # The CLI sees the public headers only; its tests may look inside.
    target_include_directories(${_target} PRIVATE "${PROJECT_SOURCE_DIR}/src")
    add_test(NAME ${_stage}/${_name} COMMAND ${_target})
    set_tests_properties(${_stage}/${_name} PROPERTIES SKIP_RETURN_CODE 77 LABELS "unit;${_stage}"
      TIMEOUT 300 ENVIRONMENT "DAYBAKE_BIN=$<TARGET_FILE:daybake_cli>")
  endforeach()
  file(GLOB _scripts CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${_stage}/*.sh")
  list(FILTER _scripts EXCLUDE REGEX "/common\\.sh$")
  foreach(_s ${_scripts})
    get_filename_component(_name ${_s} NAME_WE)
    add_test(NAME ${_stage}/${_name} COMMAND bash ${_s})
    set_tests_properties(${_stage}/${_name} PROPERTIES SKIP_RETURN_CODE 77 LABELS "e2e;${_stage}"
      TIMEOUT 300
      ENVIRONMENT "DAYBAKE_BIN=$<TARGET_FILE:daybake_cli>;DAYBAKE_SHARED_DATA=${DAYBAKE_SHARED_DATA};DAYBAKE_SOURCE_DIR=${PROJECT_SOURCE_DIR};DAYBAKE_TEST_TMP=${PROJECT_BINARY_DIR}/test-tmp;DAYBAKE_BUILD_DIR=${PROJECT_BINARY_DIR};DAYBAKE_SANITIZED=${_sanitized}")
  endforeach()
endforeach()
