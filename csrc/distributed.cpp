// The distributed exact solve (see distributed.hpp and aslb_coop/core/distributed.py).
//
// An agent below a cut condenses onto its root in ABA's first two passes (its articulated
// inertia Y = Yaba[1] and the bias at zero root torque, as the Python solver's first
// pinocchio.aba call), and, once its root acceleration a_root is known, runs only ABA's last
// pass from that prescribed root: the numbers of the Python solver's second pinocchio.aba call,
// whose root torque Y (a_root - ddq0) drives the root to a_root. An agent with children adds
// their condensed inertias at its joints inside the same passes (the Python solver does this
// with CRBA and a Schur complement: the same articulated inertias).
#include "distributed.hpp"

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "archive.hpp"
#include "median_timer.hpp"
#include "pool.hpp"

namespace aslb {

namespace {

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using VectorXd = Eigen::VectorXd;
using JointIndex = pinocchio::JointIndex;
using In = DistributedNative::In;
using Pass1 = pinocchio::impl::AbaLocalConventionForwardStep1<double, 0,
    pinocchio::JointCollectionDefaultTpl, VectorXd, VectorXd>;
using Pass2 = pinocchio::impl::AbaLocalConventionBackwardStep<double, 0,
    pinocchio::JointCollectionDefaultTpl>;
using Pass3 = pinocchio::impl::AbaLocalConventionForwardStep2<double, 0,
    pinocchio::JointCollectionDefaultTpl>;

enum Role { LEAF = 0, BODY = 1, FIXED = 2, GENERIC = 3 };

/// [R^T g; 0] for the unit quaternion [x, y, z, w] (as tree_copies.local_gravity).
Vec6 local_gravity(const Eigen::Ref<const VectorXd>& quat, const Eigen::Vector3d& g) {
  const Eigen::Quaterniond qu(quat[3], quat[0], quat[1], quat[2]);
  Vec6 out = Vec6::Zero();
  out.head<3>() = qu.toRotationMatrix().transpose() * g;
  return out;
}

struct Agent {
  AgentSpec s;
  Model model;
  Data data;
  VectorXd q, v, tau;
  Mat6 ia = Mat6::Zero();       // W = ia a_root + bias: the wrench its parent applies on it
  Vec6 bias = Vec6::Zero();
  Vec6 ap = Vec6::Zero();       // the root's a_gf at zero acceleration: [-R^T g; 0]
  Vec6 a_in = Vec6::Zero();     // its root's acceleration (LOCAL, no gravity)
  bool child = false, has_children = false;

  explicit Agent(const AgentSpec& spec)
      : s(spec), model(model_from_string(spec.archive)), data(model) {
    q = pinocchio::neutral(model);
    v = VectorXd::Zero(model.nv);
    tau = VectorXd::Zero(model.nv);
    child = s.parent >= 0;
    has_children = !s.children.empty();
    if (static_cast<int>(s.q_src.size()) != model.nq ||
        static_cast<int>(s.v_src.size()) != model.nv)
      throw std::invalid_argument("agent index maps do not match its model");
    if (child && (model.njoints < 2 || model.joints[1].nv() != 6))
      throw std::invalid_argument("a child agent needs a free-flyer root");
  }
};

}  // namespace

// Every agent runs ABA's three passes on its own model; the agent tree couples them:
// pass 1 (top-down) sends each child its root's placement and velocity (its parent joint's
// oMi, v), pass 2 (bottom-up) adds each child's condensed (ia, bias) to its parent joint's
// articulated inertia and bias and condenses the agent onto its own root, and pass 3
// (top-down) starts each child at the acceleration of its parent joint.
struct DistributedNative::Impl {
  std::vector<Agent> agents;
  std::vector<std::vector<int>> levels;      // agents by depth (0: the root agent)
  std::vector<std::vector<int>> inner;       // per level: the agents with children
  Eigen::Vector3d gravity;
  int nq = 0, nv = 0;
  VectorXd out;
  std::unique_ptr<ThreadPool> pool;

  Impl(const std::string& lumped_archive, const std::vector<AgentSpec>& specs, int threads) {
    const Model lumped = model_from_string(lumped_archive);
    gravity = lumped.gravity.linear();
    nq = lumped.nq;
    nv = lumped.nv;
    out = VectorXd::Zero(nv);
    agents.reserve(specs.size());
    std::vector<int> depth(specs.size(), 0);
    for (size_t k = 0; k < specs.size(); ++k) {
      agents.emplace_back(specs[k]);
      const int p = specs[k].parent;
      if ((k == 0) != (p < 0) || p >= static_cast<int>(k))
        throw std::invalid_argument("agents must be ordered parents first, agent 0 the root");
      depth[k] = p < 0 ? 0 : depth[static_cast<size_t>(p)] + 1;
    }
    if (agents.empty()) throw std::invalid_argument("no agent");
    const int dmax = *std::max_element(depth.begin(), depth.end());
    levels.assign(static_cast<size_t>(dmax) + 1, {});
    inner.assign(static_cast<size_t>(dmax) + 1, {});
    for (size_t k = 0; k < specs.size(); ++k) {
      levels[static_cast<size_t>(depth[k])].push_back(static_cast<int>(k));
      if (agents[k].has_children) inner[static_cast<size_t>(depth[k])].push_back(static_cast<int>(k));
    }
    pool = std::make_unique<ThreadPool>(std::max(threads - 1, 0));
  }

  Agent& at(int k) { return agents[static_cast<size_t>(k)]; }

  void scatter(Agent& a, const In& q, const In& v, const In& tau) {
    for (int i = 0; i < a.model.nq; ++i) {
      const int src = a.s.q_src[static_cast<size_t>(i)];
      if (src >= 0) a.q[i] = q[src];
    }
    for (int i = 0; i < a.model.nv; ++i) {
      const int src = a.s.v_src[static_cast<size_t>(i)];
      if (src >= 0) {
        a.v[i] = v[src];
        a.tau[i] = tau[src];
      }
    }
    if (a.child) a.tau.head<6>().setZero();  // driven by its parent's wrench
  }

  void pass1(Agent& a) {
    if (a.model.nv == 0) {  // a fixed root: children hang from the world
      for (int c : a.s.children) {
        at(c).q.head<7>() << 0, 0, 0, 0, 0, 0, 1;
        at(c).v.head<6>().setZero();
      }
      return;
    }
    const Model& m = a.model;
    Data& d = a.data;
    d.v[0].setZero();
    d.a_gf[0] = -m.gravity;
    d.f[0].setZero();
    d.oMi[0].setIdentity();
    d.u = a.tau;
    for (JointIndex i = 1; i < static_cast<JointIndex>(m.njoints); ++i) {
      Pass1::run(m.joints[i], d.joints[i], Pass1::ArgsType(m, d, a.q, a.v));
      if (a.has_children) d.oMi[i] = d.oMi[m.parents[i]] * d.liMi[i];
    }
    if (a.child) a.ap = d.liMi[1].actInv(d.a_gf[0]).toVector();
    for (size_t c = 0; c < a.s.children.size(); ++c) {
      Agent& ch = at(a.s.children[c]);
      const auto j = static_cast<size_t>(a.s.attach[c]);
      if (j == 0) {
        ch.q.head<7>() << 0, 0, 0, 0, 0, 0, 1;
        ch.v.head<6>().setZero();
        continue;
      }
      const Eigen::Quaterniond qu(d.oMi[j].rotation());
      ch.q.head<3>() = d.oMi[j].translation();
      ch.q.segment<4>(3) = qu.coeffs();
      ch.v.head<6>() = d.v[j].toVector();
    }
  }

  void pass2(Agent& a) {
    if (a.model.nv == 0) return;
    const Model& m = a.model;
    Data& d = a.data;
    for (size_t c = 0; c < a.s.children.size(); ++c) {
      const auto j = static_cast<size_t>(a.s.attach[c]);
      if (j == 0) continue;
      const Agent& ch = at(a.s.children[c]);
      d.Yaba[j] += ch.ia;
      d.f[j].toVector() += ch.bias - ch.ia * ch.ap;  // W in terms of the joint's a_gf
    }
    for (JointIndex i = static_cast<JointIndex>(m.njoints) - 1; i > 0; --i)
      Pass2::run(m.joints[i], d.joints[i], Pass2::ArgsType(m, d));
    if (!a.child) return;
    const Mat6& y = d.Yaba[1];
    a.ia = y - a.s.ie;
    a.bias = -d.u.head<6>() + y * a.ap;  // -(Y ddq0), ddq0 the root's ABA at zero torque
    if (a.s.ie_mass != 0.0) {  // the regulariser's own gravity and gyroscopic wrench
      const Vec6 g = local_gravity(a.q.segment<4>(3), gravity);
      const Eigen::Vector3d lin = a.v.head<3>(), ang = a.v.segment<3>(3);
      a.bias.head<3>() += a.s.ie_mass * (g.head<3>() - ang.cross(lin));
    }
  }

  void pass3(Agent& a) {
    if (a.model.nv == 0) {
      for (int c : a.s.children) at(c).a_in.setZero();
      return;
    }
    const Model& m = a.model;
    Data& d = a.data;
    JointIndex first = 1;
    if (a.child) {  // the root at its prescribed acceleration
      d.ddq.head<6>() = a.a_in;
      d.a_gf[1] = pinocchio::Motion(Vec6(a.ap + a.a_in));
      first = 2;
    }
    for (JointIndex i = first; i < static_cast<JointIndex>(m.njoints); ++i)
      Pass3::run(m.joints[i], d.joints[i], Pass3::ArgsType(m, d));
    for (size_t c = 0; c < a.s.children.size(); ++c) {
      Agent& ch = at(a.s.children[c]);
      const auto j = static_cast<size_t>(a.s.attach[c]);
      if (j == 0) ch.a_in.setZero();
      else ch.a_in = d.a_gf[j].toVector() - ch.ap;
    }
    for (size_t i = 0; i < a.s.out_dst.size(); ++i)
      out[a.s.out_dst[i]] = d.ddq[a.s.out_src[i]];
  }

  template <typename F>
  void each(const std::vector<int>& ks, F&& f) {
    const std::function<void(int)> g = [&](int i) { f(at(ks[static_cast<size_t>(i)])); };
    pool->run(static_cast<int>(ks.size()), g);
  }

  void solve(const In& q, const In& v, const In& tau) {
    if (q.size() != nq || v.size() != nv || tau.size() != nv)
      throw std::invalid_argument("q, v, tau do not match the lumped model's nq, nv, nv");
    for (auto& a : agents) scatter(a, q, v, tau);
    for (const auto& lv : inner) each(lv, [&](Agent& a) { pass1(a); });  // states down
    for (size_t l = levels.size(); l-- > 0;)                            // inertias up
      each(levels[l], [&](Agent& a) {
        if (!a.has_children) pass1(a);
        pass2(a);
      });
    for (const auto& lv : levels) each(lv, [&](Agent& a) { pass3(a); });  // accelerations down
  }
};

DistributedNative::DistributedNative(const std::string& lumped_archive,
                                     const std::vector<AgentSpec>& agents, int threads)
    : impl_(std::make_unique<Impl>(lumped_archive, agents, threads)) {}

DistributedNative::~DistributedNative() = default;

int DistributedNative::threads() const { return impl_->pool->size(); }

const Eigen::VectorXd& DistributedNative::solve(In q, In v, In tau) {
  impl_->solve(q, v, tau);
  return impl_->out;
}

namespace {
using coop_native::median_ns;
}  // namespace

double DistributedNative::time_solve(In q, In v, In tau, int n) {
  return median_ns(n, [&] { impl_->solve(q, v, tau); });
}

double time_aba(const std::string& archive, DistributedNative::In q, DistributedNative::In v,
                DistributedNative::In tau, int n) {
  const Model m = model_from_string(archive);
  Data d(m);
  return median_ns(n, [&] { pinocchio::aba(m, d, q, v, tau); });
}

Eigen::VectorXd aba_native(const std::string& archive, DistributedNative::In q,
                           DistributedNative::In v, DistributedNative::In tau) {
  const Model m = model_from_string(archive);
  Data d(m);
  return pinocchio::aba(m, d, q, v, tau);
}

}  // namespace aslb
