# sora::host_sim — motion generators with exact truth, a quantised 16-bit gyro
# model and the accuracy harness. Double precision, heap-free and free of host
# I/O (printing and files live in tools/), so it can also be cross-compiled
# for a microcontroller. Needs only sora::core and the C++17 standard library.
add_library(sora_host_sim STATIC
  src/motion.cpp
)
add_library(sora::host_sim ALIAS sora_host_sim)
target_include_directories(sora_host_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(sora_host_sim PUBLIC cxx_std_17)
# -ffp-contract=off: no fused multiply-adds, so a seeded stream is
# bit-identical across hosts and targets (see sora/sim/motion.hpp).
target_compile_options(sora_host_sim PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)
target_link_libraries(sora_host_sim
  PUBLIC sora::core
  PRIVATE $<BUILD_INTERFACE:sora_warnings>)

# Host-only I/O beside the models: trace readers, replay, metrics, writers.
add_subdirectory(io)
