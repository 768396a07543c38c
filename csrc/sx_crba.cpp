// crba(q) -> M on SX, both triangles filled.
#include "sx_common.hpp"

#include <pinocchio/algorithm/crba.hpp>

namespace aslb {

std::string sx_crba(const std::string& archive) {
  ADModel model = sx_model(archive);
  ADData data(model);
  SymVec q("q", model.nq);
  pinocchio::crba(model, data, q.eig);
  ADMatrix m = data.M;
  m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
  return serialise("crba", {q.sym}, {to_sx(m)}, {"q"}, {"M"});
}

}  // namespace aslb
