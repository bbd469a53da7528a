# SPDX-License-Identifier: MIT
# Zephyr module description: west/Zephyr find the build files here.
name: sora
build:
  cmake: zephyr
  kconfig: zephyr/Kconfig
