// Where doblab finds its data (config/, idl/, scripts/) and its sibling executables: always
// relative to the running executable, never through a path compiled in at build time, so that an
// installed prefix works wherever it is (docs/design.md §10).
//   installed:  <prefix>/bin/doblab  → data in <prefix>/share/doblab
//   build tree: <build>/doblab       → data in the source tree named by the file
//                                      <build>/doblab-data-dir (written by CMake at configure time)
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace doblab {

struct InstallLayoutError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The name of the marker file that a build tree holds next to its executables.
inline constexpr const char* kBuildTreeMarker = "doblab-data-dir";

// The data directory of an executable at `exe` (an absolute path): <exe dir>/../share/doblab if it
// holds config/, else the directory named in <exe dir>/doblab-data-dir. Throws InstallLayoutError
// naming both places when neither exists.
std::filesystem::path data_dir_for(const std::filesystem::path& exe);

// The running executable (/proc/self/exe, symlinks resolved).
std::filesystem::path self_executable();

// data_dir_for(self_executable()).
std::filesystem::path data_dir();

// data_dir() / relative, e.g. data_file("config/dds/loopback.xml"). Existence is not checked.
std::string data_file(const std::string& relative);

// The directory of the running executable: the launcher's node executables are its siblings in
// both layouts.
std::filesystem::path bin_dir();

}  // namespace doblab
