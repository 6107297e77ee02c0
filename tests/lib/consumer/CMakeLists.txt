# A project outside daybake's tree that finds the installed library with find_package, or
# includes daybake's source tree with add_subdirectory (-DDAYBAKE_SOURCE=...).
cmake_minimum_required(VERSION 3.22)
project(daybake_consumer LANGUAGES C)
set(DAYBAKE_SOURCE "" CACHE PATH "daybake's source tree, for add_subdirectory instead of find_package")
set(DAYBAKE_LINK daybake::daybake CACHE STRING "daybake::daybake (shared) or daybake::daybake_static")
if(DAYBAKE_SOURCE)
  add_subdirectory("${DAYBAKE_SOURCE}" daybake EXCLUDE_FROM_ALL)
else()
  find_package(daybake 0.1 REQUIRED CONFIG)
endif()
add_executable(example "${CMAKE_CURRENT_SOURCE_DIR}/../example.c")
target_link_libraries(example PRIVATE ${DAYBAKE_LINK})
