# libFuzzer targets (DAYBAKE_FUZZ=ON, clang): the whole project is compiled with
# -fsanitize=fuzzer-no-link plus ASan and UBSan (top-level CMakeLists.txt); each harness links
# libFuzzer's main. tests/fuzz/run.sh runs them; corpus/<target>/ holds their seed inputs.
set(_fuzz_targets
  json daybake_manifest
  scene daybake_scene
  timezone daybake_sun
  tzif daybake_sun
  heightmap daybake_terrain)
list(LENGTH _fuzz_targets _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE 0 ${_last} 2)
  math(EXPR _j "${_i} + 1")
  list(GET _fuzz_targets ${_i} _name)
  list(GET _fuzz_targets ${_j} _lib)
  add_executable(fuzz_${_name} "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${_name}.c")
  target_link_libraries(fuzz_${_name} PRIVATE ${_lib})
  target_link_options(fuzz_${_name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/fuzz")
  # every seed input once, as a quick regression test of the corpus
  add_test(NAME fuzz/${_name}_corpus COMMAND fuzz_${_name} -runs=0 "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_name}")
  set_tests_properties(fuzz/${_name}_corpus PROPERTIES LABELS "fuzz" TIMEOUT 300)
endforeach()
add_custom_target(fuzz DEPENDS fuzz_json fuzz_scene fuzz_timezone fuzz_tzif fuzz_heightmap)
