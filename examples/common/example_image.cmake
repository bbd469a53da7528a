# SPDX-License-Identifier: MIT
# examples/common — shared CMake for the bare-metal example images.
#
#   example_image(<name> SOURCES <files...> LIBS <libs...>)
#
# Links <name>.elf with the start-up file and the linker script configured
# from the memory map below (set these for your part), against newlib-nano's
# libc (memcpy/memset only; no stdio, no heap: nothing calls malloc), and
# prints its flash and RAM use after the build (<name>.size.txt).
set(EXAMPLE_FLASH_ORIGIN "0x00000000" CACHE STRING "Flash start address")
set(EXAMPLE_FLASH_SIZE "256K" CACHE STRING "Flash size")
set(EXAMPLE_RAM_ORIGIN "0x20000000" CACHE STRING "RAM start address")
set(EXAMPLE_RAM_SIZE "16K" CACHE STRING "RAM size")
set(EXAMPLE_STACK_SIZE "0x800" CACHE STRING "Main stack size (bytes), at the top of RAM")
set(EXAMPLE_CORE_CLOCK_HZ "16000000" CACHE STRING "Core clock SysTick counts, Hz")
option(EXAMPLE_SIMULATED_GYRO
  "Compile the simulated ICM-42688-P in (QEMU demo); OFF: board_template.c, your SPI" ON)

set(_example_common ${CMAKE_CURRENT_LIST_DIR})

function(example_image name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;DEFINES" ${ARGN})
  configure_file(${_example_common}/cortex_m.ld.in ${CMAKE_CURRENT_BINARY_DIR}/${name}.ld @ONLY)
  set(_board ${_example_common}/board_template.c)
  set(_libs ${ARG_LIBS})
  if(EXAMPLE_SIMULATED_GYRO)
    set(_board ${_example_common}/board_qemu_sim.c ${_example_common}/sim_gyro.cpp)
    list(APPEND _libs sora::host_sim)
  endif()
  add_executable(${name} ${ARG_SOURCES} ${_board}
    ${_example_common}/startup_cortex_m.c ${_example_common}/console.c)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" C_STANDARD 99 C_EXTENSIONS OFF)
  target_include_directories(${name} PRIVATE ${_example_common})
  target_compile_definitions(${name} PRIVATE BOARD_CORE_CLOCK_HZ=${EXAMPLE_CORE_CLOCK_HZ}u
    $<$<BOOL:${EXAMPLE_SIMULATED_GYRO}>:EXAMPLE_SIMULATED_GYRO=1> ${ARG_DEFINES})
  target_link_libraries(${name} PRIVATE ${_libs} sora_warnings)
  target_link_options(${name} PRIVATE -T${CMAKE_CURRENT_BINARY_DIR}/${name}.ld -nostartfiles
    --specs=nano.specs -Wl,--gc-sections -Wl,-Map=$<TARGET_FILE:${name}>.map)
  target_link_libraries(${name} PRIVATE c gcc)
  set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/${name}.ld)
  if(CMAKE_SIZE)
    add_custom_command(TARGET ${name} POST_BUILD
      COMMAND ${CMAKE_SIZE} -A $<TARGET_FILE:${name}> > $<TARGET_FILE:${name}>.size.txt
      COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}>
      VERBATIM)
  endif()
endfunction()
