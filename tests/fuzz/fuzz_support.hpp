// Shared by the libFuzzer targets: a per-process scratch directory for the parsers whose entry
// point takes a path (ROS YAML, DXF, scene.json), removed when the fuzzer exits.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace reasonnavi::fuzz {

// The scratch directory, made on first use.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path kDir = [] {
    std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("reasonnavi_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(ScratchDir(), ec);
    });
    return d;
  }();
  return kDir;
}

// Writes `size` bytes to `name` in the scratch directory (replacing it) and returns its path.
inline std::filesystem::path WriteScratch(const std::string& name, const std::uint8_t* data,
                                          std::size_t size) {
  std::filesystem::path path = ScratchDir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace reasonnavi::fuzz
