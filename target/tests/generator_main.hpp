// SPDX-License-Identifier: MIT
// sora target tests — the command line every host generator of committed
// reference data shares (gen_reference.cpp, gen_firmware_reference.cpp):
//   <tool>              prints the generated header to stdout
//   <tool> --check F    exits 1 unless F is exactly what it would print
#pragma once

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace sora_target {

inline int generator_main(int argc, char** argv, const char* tool, const std::string& text) {
  if (argc == 3 && std::string(argv[1]) == "--check") {
    std::ifstream in(argv[2], std::ios::binary);
    std::stringstream file;
    file << in.rdbuf();
    if (file.str() != text) {
      std::cerr << argv[2] << " is out of date: regenerate it with\n  " << tool << " > " << argv[2]
                << "\n";
      return 1;
    }
    std::cout << argv[2] << " matches the generator\n";
    return 0;
  }
  if (argc != 1) {
    std::cerr << "usage: " << tool << " [--check FILE]\n";
    return 2;
  }
  std::cout << text;
  return 0;
}

}  // namespace sora_target
