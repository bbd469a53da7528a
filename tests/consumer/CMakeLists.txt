# SPDX-License-Identifier: MIT
# sora as others see it: consumer projects (installed package, pkg-config,
# add_subdirectory, FetchContent), every public header alone under a strict
# warning set and under C++14, the cross toolchain file's errors, the
# build-system manifests and the API reference. Run from the top-level
# CMakeLists.txt when tests are built. Each test is a cmake -P script (or
# python3) that runs its own configure/compile steps at test time.
enable_language(C)

set(_here ${CMAKE_CURRENT_SOURCE_DIR})
set(_work ${CMAKE_CURRENT_BINARY_DIR})

# Consumer projects: tests/consumer/app built against sora four ways, and
# against the Zephyr module, the ESP-IDF component, the Arduino bundle and
# library.json the way those build systems read them (none of them can run
# here: stand-ins for their functions, or their compile rules by hand).
foreach(_mode IN ITEMS package pkgconfig subdirectory fetch zephyr esp-idf arduino platformio)
  add_test(NAME consumer.${_mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${_mode} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DBINARY_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${_work}/${_mode}
            -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
            -DVERSION=${PROJECT_VERSION} -P ${_here}/run_consumer.cmake)
  set_tests_properties(consumer.${_mode} PROPERTIES LABELS consumer TIMEOUT 300
    SKIP_RETURN_CODE 77)
endforeach()
# Both install the build tree: not at the same time as each other.
set_tests_properties(consumer.package consumer.pkgconfig PROPERTIES RESOURCE_LOCK sora_install)

# Public headers, each alone (version.hpp from the build tree included).
set(_roots ${PROJECT_SOURCE_DIR}/lib/include ${PROJECT_SOURCE_DIR}/port/include
  ${SORA_GENERATED_INCLUDE_DIR})
foreach(_mode IN ITEMS strict cxx14)
  add_test(NAME consumer.headers_${_mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${_mode} -DCXX=${CMAKE_CXX_COMPILER}
            -DCC=${CMAKE_C_COMPILER} "-DHEADER_ROOTS=${_roots}" "-DINCLUDE_DIRS=${_roots}"
            -DWORK_DIR=${_work}/headers_${_mode} -P ${_here}/header_check.cmake)
  set_tests_properties(consumer.headers_${_mode} PROPERTIES LABELS consumer TIMEOUT 300)
endforeach()

# toolchain/arm-none-eabi.cmake: its configure errors (skipped without the
# cross compiler, like the target tests).
add_test(NAME toolchain.configure_errors
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${_work}/toolchain
          -DGENERATOR=${CMAKE_GENERATOR} -P ${_here}/toolchain_check.cmake)
set_tests_properties(toolchain.configure_errors PROPERTIES LABELS "consumer;toolchain"
  TIMEOUT 300 SKIP_RETURN_CODE 77)

# The manifests (library.json, arduino/library.properties and its bundle,
# zephyr/, idf_component.yml): valid, this version, the same sources as
# cmake/sora_sources.cmake, paths that exist.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  list(JOIN SORA_CORE_SOURCES "," _core)
  list(JOIN SORA_PORT_SOURCES "," _port)
  add_test(NAME consumer.manifests
    COMMAND ${Python3_EXECUTABLE} ${_here}/check_manifests.py --root ${PROJECT_SOURCE_DIR}
            --version ${PROJECT_VERSION} --core-sources ${_core} --port-sources ${_port}
            --cmake ${CMAKE_COMMAND} --bundle ${_work}/manifests)
  set_tests_properties(consumer.manifests PROPERTIES LABELS consumer TIMEOUT 60)
endif()

# The API reference (Doxyfile): builds into the build tree without a warning.
find_program(SORA_DOXYGEN doxygen)
add_test(NAME consumer.doxygen
  COMMAND ${CMAKE_COMMAND} -DDOXYGEN=${SORA_DOXYGEN} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${_work}/doxygen -DEXTRA_INPUT=${SORA_GENERATED_INCLUDE_DIR}
          -P ${_here}/doxygen_check.cmake)
set_tests_properties(consumer.doxygen PROPERTIES LABELS consumer TIMEOUT 300
  SKIP_RETURN_CODE 77)
