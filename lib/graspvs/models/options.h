// Model options read from the config's model.* keys. No LibTorch, so configs and apps that only
// read them stay cheap to compile.
#pragma once

#include <string>

namespace graspvs {

struct ModelOptions {
  std::string name = "grasp_cnn";
  int input_size = 224;  // the crop's out_size
  double dropout = 0.5;

  std::string Validate() const;  // empty when valid, else "model.<key> ..."
};

}  // namespace graspvs
