// Frame kinematics on SX: per frame, q -> (p [3], R [3x3], J [6 x nv]) in the reference frame
// ``reference`` (0 WORLD, 1 LOCAL, 2 LOCAL_WORLD_ALIGNED, pinocchio.ReferenceFrame's values).
#include "sx_common.hpp"

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include <stdexcept>

namespace aslb {

std::vector<std::string> sx_frames(const std::string& archive, const std::vector<int>& frames,
                                   int reference) {
  ADModel model = sx_model(archive);
  ADData data(model);
  if (reference < 0 || reference > 2) throw std::invalid_argument("reference must be 0, 1 or 2");
  for (int f : frames)
    if (f < 0 || f >= model.nframes) throw std::invalid_argument("frame id out of range");
  SymVec q("q", model.nq);
  pinocchio::computeJointJacobians(model, data, q.eig);
  pinocchio::updateFramePlacements(model, data);
  const auto ref = static_cast<pinocchio::ReferenceFrame>(reference);
  std::vector<std::string> out;
  for (int f : frames) {
    Eigen::Matrix<SX, 6, Eigen::Dynamic> jac(6, model.nv);
    jac.setZero();
    pinocchio::getFrameJacobian(model, data, static_cast<pinocchio::FrameIndex>(f), ref, jac);
    const auto& m = data.oMf[static_cast<size_t>(f)];
    out.push_back(serialise("frame_" + model.frames[static_cast<size_t>(f)].name, {q.sym},
                            {to_sx(m.translation()), to_sx(m.rotation()), to_sx(jac)}, {"q"},
                            {"p", "R", "J"}));
  }
  return out;
}

}  // namespace aslb
