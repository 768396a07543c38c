// computeCoriolisMatrix(q, v) -> C on SX (C v is the Coriolis/centrifugal term).
#include "sx_common.hpp"

#include <pinocchio/algorithm/rnea.hpp>

namespace aslb {

std::string sx_coriolis(const std::string& archive) {
  ADModel model = sx_model(archive);
  ADData data(model);
  SymVec q("q", model.nq), v("v", model.nv);
  pinocchio::computeCoriolisMatrix(model, data, q.eig, v.eig);
  return serialise("coriolis", {q.sym, v.sym}, {to_sx(data.C)}, {"q", "v"}, {"C"});
}

}  // namespace aslb
