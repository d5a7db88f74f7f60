#include <iostream>

#include "cli/commands.hpp"

namespace doblab::cli {

int cmd_demo(const Args& args) {
  const std::string config = std::string(DOBLAB_SOURCE_DIR) + "/config/paper/fig6_regulation.yaml";
  Args a{config};
  a.insert(a.end(), args.begin(), args.end());
  std::cout << "doblab demo: paper Fig. 6 regulation (" << config << ")\n";
  return cmd_run(a);
}

}  // namespace doblab::cli
