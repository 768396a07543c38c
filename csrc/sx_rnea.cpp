// rnea(q, v, a) -> tau, nonLinearEffects(q, v) -> C v + G, computeGeneralizedGravity(q) -> G.
#include "sx_common.hpp"

#include <pinocchio/algorithm/rnea.hpp>

namespace aslb {

std::string sx_rnea(const std::string& archive) {
  ADModel model = sx_model(archive);
  ADData data(model);
  SymVec q("q", model.nq), v("v", model.nv), a("a", model.nv);
  pinocchio::rnea(model, data, q.eig, v.eig, a.eig);
  return serialise("rnea", {q.sym, v.sym, a.sym}, {to_sx(data.tau)}, {"q", "v", "a"}, {"tau"});
}

std::string sx_nle(const std::string& archive) {
  ADModel model = sx_model(archive);
  ADData data(model);
  SymVec q("q", model.nq), v("v", model.nv);
  pinocchio::nonLinearEffects(model, data, q.eig, v.eig);
  return serialise("nle", {q.sym, v.sym}, {to_sx(data.nle)}, {"q", "v"}, {"nle"});
}

std::string sx_gravity(const std::string& archive) {
  ADModel model = sx_model(archive);
  ADData data(model);
  SymVec q("q", model.nq);
  pinocchio::computeGeneralizedGravity(model, data, q.eig);
  return serialise("gravity", {q.sym}, {to_sx(data.g)}, {"q"}, {"g"});
}

}  // namespace aslb
