// Pinocchio models handed over from Python as their boost text archive.
#pragma once

#include <pinocchio/multibody/fwd.hpp>

#include <string>

namespace aslb {

/// A Pinocchio model from its text archive (Python ``pin.Model.saveToString()``).
pinocchio::Model model_from_string(const std::string& archive);

}  // namespace aslb
