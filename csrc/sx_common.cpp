#include "sx_common.hpp"

namespace aslb {

ADModel sx_model(const std::string& archive) {
  return model_from_string(archive).cast<SX>();
}

SymVec::SymVec(const std::string& name, int n) : sym(SX::sym(name, n)), eig(n) {
  pinocchio::casadi::copy(sym, eig);
}

std::string serialise(const std::string& name, const std::vector<SX>& in,
                      const std::vector<SX>& out, const std::vector<std::string>& in_names,
                      const std::vector<std::string>& out_names) {
  casadi::Dict opts;
  opts["cse"] = true;
  casadi::Function f(name, in, out, in_names, out_names, opts);
  return f.serialize();
}

}  // namespace aslb
