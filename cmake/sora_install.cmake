# SPDX-License-Identifier: MIT
# sora — install and export rules: headers, the static libraries, the CMake
# package (find_package(sora CONFIG): sora::core, sora::port and, when built,
# sora::host_sim) and a pkg-config file (sora.pc). The same targets are
# exported into the build tree (soraTargets.cmake there), so a project can
# also point sora_DIR at a build directory.
include(CMakePackageConfigHelpers)

set(SORA_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sora CACHE STRING
  "Where soraConfig.cmake is installed, relative to the prefix")
set(SORA_INSTALL_PKGCONFIGDIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig CACHE STRING
  "Where sora.pc is installed, relative to the prefix")

set(_sora_export_targets sora_core sora_port)
set(_sora_include_roots ${PROJECT_SOURCE_DIR}/lib/include ${PROJECT_SOURCE_DIR}/port/include)
# host_sim links sora_port, and is built on hosts and in cross builds with
# target images; sim_io (files, std::string) stays a build-tree library.
if(TARGET sora_host_sim)
  list(APPEND _sora_export_targets sora_host_sim)
  list(APPEND _sora_include_roots ${PROJECT_SOURCE_DIR}/host_sim/include)
endif()

install(TARGETS ${_sora_export_targets} EXPORT soraTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# (The include dir is each target's $<INSTALL_INTERFACE:...>.)
foreach(_root IN LISTS _sora_include_roots)
  install(DIRECTORY ${_root}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()
install(FILES ${SORA_GENERATED_INCLUDE_DIR}/sora/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sora)

install(EXPORT soraTargets NAMESPACE sora:: DESTINATION ${SORA_INSTALL_CMAKEDIR})
export(EXPORT soraTargets NAMESPACE sora:: FILE ${PROJECT_BINARY_DIR}/soraTargets.cmake)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/soraConfig.cmake.in
  ${PROJECT_BINARY_DIR}/soraConfig.cmake
  INSTALL_DESTINATION ${SORA_INSTALL_CMAKEDIR})
# 0.x: SameMajorVersion, as the issue asks; a 0.2 is still "compatible" with a
# request for 0.1 by CMake's rule, so say in CHANGELOG.md when 0.x breaks.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/soraConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/soraConfig.cmake ${PROJECT_BINARY_DIR}/soraConfigVersion.cmake
  DESTINATION ${SORA_INSTALL_CMAKEDIR})

# pkg-config: one package for the firmware libraries (port needs core, so the
# link order is port then core). Paths relative to the .pc file's own
# location, so an installed tree can be moved.
file(RELATIVE_PATH SORA_PC_PREFIX_FROM_PCDIR
  /${SORA_INSTALL_PKGCONFIGDIR} /)
string(REGEX REPLACE "/$" "" SORA_PC_PREFIX_FROM_PCDIR "${SORA_PC_PREFIX_FROM_PCDIR}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/sora.pc.in ${PROJECT_BINARY_DIR}/sora.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/sora.pc DESTINATION ${SORA_INSTALL_PKGCONFIGDIR})
