# sora-verify: the SORA paper's numerical check of R_SORA (eq. (19)-(24)).
# sora_verify_lib holds the computations and their text formatting (tested in
# tests/verify_test.cpp).
add_library(sora_verify_lib STATIC
  src/sequences.cpp
  src/report.cpp
)
target_include_directories(sora_verify_lib PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sora_verify_lib PUBLIC sora::core PRIVATE sora_warnings)

