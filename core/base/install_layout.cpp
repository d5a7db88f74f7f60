#include "core/base/install_layout.hpp"

#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace doblab {

fs::path data_dir_for(const fs::path& exe) {
  const fs::path dir = exe.parent_path();
  const fs::path installed = (dir / ".." / "share" / "doblab").lexically_normal();
  std::error_code ec;
  if (fs::is_directory(installed / "config", ec)) return installed;

  const fs::path marker = dir / kBuildTreeMarker;
  std::ifstream in(marker);
  if (in) {
    std::string line;
    std::getline(in, line);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    const fs::path source(line);
    if (source.is_absolute() && fs::is_directory(source / "config", ec)) return source;
    throw InstallLayoutError(marker.string() + ": names '" + line +
                             "', expected the absolute path of a doblab source tree (a directory with config/)");
  }
  throw InstallLayoutError("cannot find doblab's data for " + exe.string() + ": neither " + (installed / "config").string() +
                           " (installed layout) nor " + marker.string() + " (build tree) exists");
}

fs::path self_executable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InstallLayoutError("cannot read /proc/self/exe: " + ec.message());
  return self;
}

fs::path data_dir() {
  static const fs::path dir = data_dir_for(self_executable());
  return dir;
}

std::string data_file(const std::string& relative) { return (data_dir() / relative).string(); }

fs::path bin_dir() { return self_executable().parent_path(); }

}  // namespace doblab
