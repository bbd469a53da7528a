find_package(GTest REQUIRED)
include(GoogleTest)

# A sanitized twin of the core, built from the core's own source list so the
# two can never drift apart.
get_target_property(_sora_core_sources sora_core SOURCES)
get_target_property(_sora_core_dir sora_core SOURCE_DIR)
list(TRANSFORM _sora_core_sources PREPEND "${_sora_core_dir}/")

set(SORA_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)

if(SORA_SANITIZER_TESTS)
  add_library(sora_core_sanitized STATIC ${_sora_core_sources})
  target_include_directories(sora_core_sanitized PUBLIC
    $<TARGET_PROPERTY:sora_core,INTERFACE_INCLUDE_DIRECTORIES>)
  target_compile_options(sora_core_sanitized PRIVATE -fno-exceptions -fno-rtti
    ${SORA_SANITIZE_FLAGS})
  target_link_libraries(sora_core_sanitized PRIVATE sora_warnings)
  target_link_options(sora_core_sanitized INTERFACE ${SORA_SANITIZE_FLAGS})
endif()

# sora_add_test(<name> SOURCES <files...> [LIBS <plain libs...>]
#               [SANITIZED_LIBS <sanitized counterparts...>])
# Builds <name> against sora::core and, when SORA_SANITIZER_TESTS is on,
# <name>_sanitized with ASan+UBSan against the sanitized core. Both are
# registered with CTest, one CTest test per GoogleTest case.
function(sora_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;SANITIZED_LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sora::core ${ARG_LIBS} sora_warnings
    GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SORA_SHARED_TRACES_DIR="${PROJECT_SOURCE_DIR}/../shared/traces")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
  if(SORA_SANITIZER_TESTS)
    add_executable(${name}_sanitized ${ARG_SOURCES})
    target_compile_options(${name}_sanitized PRIVATE ${SORA_SANITIZE_FLAGS})
    target_link_libraries(${name}_sanitized PRIVATE sora_core_sanitized
      ${ARG_SANITIZED_LIBS} sora_warnings GTest::gtest_main)
    target_compile_definitions(${name}_sanitized PRIVATE SORA_SANITIZED_BUILD=1
      SORA_SHARED_TRACES_DIR="${PROJECT_SOURCE_DIR}/../shared/traces")
    gtest_discover_tests(${name}_sanitized DISCOVERY_MODE PRE_TEST
      DISCOVERY_TIMEOUT 60 TEST_SUFFIX .sanitized)
  endif()
endfunction()

sora_add_test(core_tests SOURCES
  scalar_test.cpp
  rotation_test.cpp
  euler_test.cpp
  integrator_test.cpp
  conventions_test.cpp
)

# The fixed-point core (sora/fixed/*.hpp).
sora_add_test(fixed_tests SOURCES
  fixed_q_test.cpp
  fixed_trig_test.cpp
  fixed_math_test.cpp
)
# fixed_trig_test.cpp runs the same header-only error sweep as the
# sora-trig-error tool, so the figures quoted in trig.hpp are the tested ones.
foreach(_t fixed_tests fixed_tests_sanitized)
  if(TARGET ${_t})
    target_include_directories(${_t} PRIVATE ${PROJECT_SOURCE_DIR}/tools/trig_error)
  endif()
endforeach()
