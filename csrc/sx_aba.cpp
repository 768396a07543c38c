// aba(q, v, tau) -> ddq on SX (LOCAL convention, as pinocchio.aba).
#include "sx_common.hpp"

#include <pinocchio/algorithm/aba.hpp>

namespace aslb {

std::string sx_aba(const std::string& archive) {
  ADModel model = sx_model(archive);
  ADData data(model);
  SymVec q("q", model.nq), v("v", model.nv), tau("tau", model.nv);
  pinocchio::aba(model, data, q.eig, v.eig, tau.eig);
  return serialise("aba", {q.sym, v.sym, tau.sym}, {to_sx(data.ddq)}, {"q", "v", "tau"},
                   {"ddq"});
}

}  // namespace aslb
