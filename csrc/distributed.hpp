// The exact distributed forward dynamics of a split in C++ (the algorithm of
// aslb_coop/core/distributed.py): agents' own ABA passes, condensation onto the interfaces,
// the root's small solve, accelerations back down. Built from the Python solver's working
// copies (model archives and index maps), run once per solve.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace aslb {

/// One agent as prepared by aslb_coop.core.distributed.DistributedSolver.
struct AgentSpec {
  int role = 0;                       // 0 leaf, 1 body, 2 fixed, 3 generic
  std::string archive;                // its working copy (moved root, regulariser)
  int parent = -1;                    // parent agent, -1 for the root agent
  std::vector<int> children;          // child agents
  std::vector<int> attach;            // per child: joint id in this model (0: the world)
  std::vector<int> q_src, v_src;      // per agent coordinate: lumped index, -1 kept / from FK
  int root_source = 0;                // 0 none, 1 lumped, 2 world, 3 forward kinematics
  int parent_joint = 0;               // lumped joint its root sits on
  Eigen::Matrix<double, 6, 6> ie = Eigen::Matrix<double, 6, 6>::Zero();  // regulariser
  double ie_mass = 0.0;
  std::vector<int> out_dst, out_src;  // lumped ddq[out_dst] = agent ddq[out_src]
};

class ThreadPool;

/// The compiled solver; ``solve`` returns the lumped accelerations [m/s^2, rad/s^2].
class DistributedNative {
 public:
  DistributedNative(const std::string& lumped_archive, const std::vector<AgentSpec>& agents,
                    int threads);
  ~DistributedNative();
  using In = Eigen::Ref<const Eigen::VectorXd>;
  /// The lumped accelerations (a reference to the solver's buffer, valid until the next solve).
  const Eigen::VectorXd& solve(In q, In v, In tau);
  /// Median [ns] of ``n`` solves at (q, v, tau), timed inside C++.
  double time_solve(In q, In v, In tau, int n);
  int threads() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Median [ns] of ``n`` calls of pinocchio::aba on the model of ``archive`` (same compiler).
double time_aba(const std::string& archive, DistributedNative::In q, DistributedNative::In v,
                DistributedNative::In tau, int n);

/// pinocchio::aba on the model of ``archive`` (a double check of the compiled headers).
Eigen::VectorXd aba_native(const std::string& archive, DistributedNative::In q,
                           DistributedNative::In v, DistributedNative::In tau);

}  // namespace aslb
