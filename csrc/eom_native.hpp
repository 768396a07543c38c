// The agents' equations of motion (crba + computeCoriolisMatrix + computeGeneralizedGravity,
// what eq. (28) needs) compiled, lumped against agents serial and agents on the persistent
// thread pool, timed inside C++ (like for like: compiled agents against the compiled lumped).
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace aslb {

class EomNative {
 public:
  using In = Eigen::Ref<const Eigen::VectorXd>;
  /// ``archives[0]`` the lumped model, the rest the agents; ``threads`` counts the caller.
  EomNative(const std::vector<std::string>& archives, int threads);
  ~EomNative();
  void set_state(int k, In q, In v);
  /// Median [ns] over ``n`` calls of: model k's EoM.
  double time_model(int k, int n);
  /// ... every agent's EoM, one after the other (``parallel`` false) or on the pool.
  double time_agents(int n, bool parallel);
  /// ... a hand-off to the pool: one task per thread, each waiting (at most 200 us) until
  /// every thread holds one, so the workers must take part: the fixed cost of a parallel
  /// region (a round trip through every worker).
  /// Median over the round trips where every worker came within 200 us (-1: none did).
  double time_handoff(int n);
  /// Share of time_handoff's round trips where a worker did not come within 200 us.
  double handoff_timeouts() const;
  /// The fastest of time_handoff's complete round trips [ns] (-1: none): the uncontended cost.
  double handoff_min() const;
  /// Share of the agents' tasks that the workers ran during time_agents(n, true) (0: the
  /// caller ran them all, e.g. no core was free for a worker).
  double worker_share() const;
  /// Model k's EoM terms at its state (M symmetric, C, G), for checks.
  std::vector<Eigen::MatrixXd> terms(int k);
  int threads() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aslb
