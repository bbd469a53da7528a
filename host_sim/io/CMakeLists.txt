# SPDX-License-Identifier: MIT
# sora::sim_io — host-only trace readers, replay pipeline, metrics and
# writers (CSV, TUM, SVG, summary). Kept apart from sora::host_sim, whose
# models stay heap-free and free of I/O so they also build for a target:
# this library uses std::string, std::vector, files and virtual calls.
add_library(sora_sim_io STATIC
  src/spacing.cpp
  src/trace_reader.cpp
  src/metrics.cpp
  src/replay.cpp
  src/outputs.cpp
  src/chip_path.cpp
  src/output_file.cpp
)
add_library(sora::sim_io ALIAS sora_sim_io)
set_target_properties(sora_sim_io PROPERTIES EXPORT_NAME sim_io)
target_include_directories(sora_sim_io ${SORA_SYSTEM_INCLUDES} PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(sora_sim_io PUBLIC cxx_std_17)
target_link_libraries(sora_sim_io
  PUBLIC sora_host_sim  # by name, so tests can swap in its sanitized twin
  PRIVATE $<BUILD_INTERFACE:sora_warnings>)
