#include "archive.hpp"

#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

namespace aslb {

pinocchio::Model model_from_string(const std::string& archive) {
  pinocchio::Model model;
  model.loadFromString(archive);
  return model;
}

}  // namespace aslb
