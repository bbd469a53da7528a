# SPDX-License-Identifier: MIT
# Included by app/CMakeLists.txt (SORA_CONSUME=zephyr): stand-ins for the
# few Zephyr build functions sora's module uses (Zephyr's
# cmake/modules/extensions.cmake), with the same effect on a host build, then
# the module's CMakeLists.txt as Zephyr adds it (module.yml: cmake: zephyr).
# Kconfig is not evaluated: CONFIG_SORA and CONFIG_SORA_PORT are set as a
# prj.conf would.

# Zephyr: every zephyr_library links zephyr_interface, which carries the
# include dirs and options of zephyr_include_directories() & co.
add_library(zephyr_interface INTERFACE)
target_compile_options(zephyr_interface INTERFACE -fno-exceptions -fno-rtti)
macro(zephyr_library_named name)
  set(ZEPHYR_CURRENT_LIBRARY ${name})
  add_library(${name} STATIC)
  target_link_libraries(${name} PUBLIC zephyr_interface)
endmacro()
function(zephyr_library_sources)
  target_sources(${ZEPHYR_CURRENT_LIBRARY} PRIVATE ${ARGN})
endfunction()
function(zephyr_include_directories)
  foreach(_dir IN LISTS ARGN)
    if(NOT IS_DIRECTORY ${_dir})
      message(FATAL_ERROR "zephyr_include_directories: ${_dir} does not exist")
    endif()
  endforeach()
  target_include_directories(zephyr_interface INTERFACE ${ARGN})
endfunction()

set(CONFIG_SORA y)
set(CONFIG_SORA_PORT y)
set(CMAKE_CXX_STANDARD 17)  # CONFIG_STD_CPP17
add_subdirectory(${SORA_SOURCE_DIR}/zephyr sora_module)
if(NOT TARGET sora)
  message(FATAL_ERROR "zephyr/CMakeLists.txt defined no library 'sora'")
endif()
set(SORA_APP_LIBS sora)
