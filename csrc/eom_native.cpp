#include "eom_native.hpp"

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <stdexcept>

#include "archive.hpp"
#include "median_timer.hpp"
#include "pool.hpp"

namespace aslb {

namespace {
struct Body {
  pinocchio::Model model;
  pinocchio::Data data;
  Eigen::VectorXd q, v;
  explicit Body(const std::string& a) : model(model_from_string(a)), data(model) {
    q = pinocchio::neutral(model);
    v = Eigen::VectorXd::Zero(model.nv);
  }
  void eom() {
    if (model.nv == 0) return;
    pinocchio::crba(model, data, q);
    pinocchio::computeCoriolisMatrix(model, data, q, v);
    pinocchio::computeGeneralizedGravity(model, data, q);
  }
};

using coop_native::median_ns;
}  // namespace

struct EomNative::Impl {
  std::vector<Body> bodies;
  std::vector<int> agents;  // indices of the agents with dofs, the costliest first
  std::unique_ptr<ThreadPool> pool;
  std::function<void(int)> agent_task, barrier;
  std::atomic<int> arrived{0};
  std::atomic<bool> timed_out{false};
  double timeouts = 0.0;
  double handoff_min = -1.0;
  long parallel_tasks = 0, worker_before = 0, worker_after = 0;
};

EomNative::EomNative(const std::vector<std::string>& archives, int threads)
    : impl_(std::make_unique<Impl>()) {
  if (archives.size() < 2) throw std::invalid_argument("need the lumped model and an agent");
  impl_->bodies.reserve(archives.size());
  for (const auto& a : archives) impl_->bodies.emplace_back(a);
  for (size_t k = 1; k < archives.size(); ++k)
    if (impl_->bodies[k].model.nv > 0) impl_->agents.push_back(static_cast<int>(k));
  std::sort(impl_->agents.begin(), impl_->agents.end(), [this](int a, int b) {
    return impl_->bodies[static_cast<size_t>(a)].model.nv >
           impl_->bodies[static_cast<size_t>(b)].model.nv;
  });
  impl_->pool = std::make_unique<ThreadPool>(std::max(threads - 1, 0));
  impl_->agent_task = [this](int i) {
    impl_->bodies[static_cast<size_t>(impl_->agents[static_cast<size_t>(i)])].eom();
  };
  impl_->barrier = [this](int) {
    const int m = impl_->pool->size();
    impl_->arrived.fetch_add(1);
    const auto t0 = std::chrono::steady_clock::now();
    while (impl_->arrived.load() < m) {
      ASLB_PAUSE();
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > 2e-4) {
        impl_->timed_out.store(true);
        break;
      }
    }
  };
}

EomNative::~EomNative() = default;

int EomNative::threads() const { return impl_->pool->size(); }

void EomNative::set_state(int k, In q, In v) {
  if (k < 0 || k >= static_cast<int>(impl_->bodies.size())) throw std::out_of_range("model k");
  Body& b = impl_->bodies[static_cast<size_t>(k)];
  if (q.size() != b.model.nq || v.size() != b.model.nv)
    throw std::invalid_argument("q, v do not match the model's nq, nv");
  b.q = q;
  b.v = v;
}

double EomNative::time_model(int k, int n) {
  if (k < 0 || k >= static_cast<int>(impl_->bodies.size())) throw std::out_of_range("model k");
  Body& b = impl_->bodies[static_cast<size_t>(k)];
  return median_ns(n, [&] { b.eom(); });
}

double EomNative::time_agents(int n, bool parallel) {
  const int m = static_cast<int>(impl_->agents.size());
  if (parallel) {
    impl_->worker_before = impl_->pool->worker_tasks();
    const double t = median_ns(n, [&] { impl_->pool->run(m, impl_->agent_task); });
    impl_->worker_after = impl_->pool->worker_tasks();
    impl_->parallel_tasks = static_cast<long>(std::max(n, 1)) * m;
    return t;
  }
  return median_ns(n, [&] {
    for (int i = 0; i < m; ++i) impl_->agent_task(i);
  });
}

double EomNative::time_handoff(int n) {
  const int m = impl_->pool->size();
  std::vector<double> t;
  int missed = 0;
  for (int i = 0; i < std::max(n, 1); ++i) {
    impl_->arrived.store(0);
    impl_->timed_out.store(false);
    const auto t0 = std::chrono::steady_clock::now();
    impl_->pool->run(m, impl_->barrier);
    const double dt =
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    if (impl_->timed_out.load()) ++missed;
    else t.push_back(dt);
  }
  impl_->timeouts = static_cast<double>(missed) / std::max(n, 1);
  if (t.empty()) return -1.0;
  impl_->handoff_min = *std::min_element(t.begin(), t.end());
  std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

double EomNative::handoff_timeouts() const { return impl_->timeouts; }

double EomNative::handoff_min() const { return impl_->handoff_min; }

double EomNative::worker_share() const {
  if (impl_->parallel_tasks == 0) return 0.0;
  return static_cast<double>(impl_->worker_after - impl_->worker_before) /
         static_cast<double>(impl_->parallel_tasks);
}

std::vector<Eigen::MatrixXd> EomNative::terms(int k) {
  if (k < 0 || k >= static_cast<int>(impl_->bodies.size())) throw std::out_of_range("model k");
  Body& b = impl_->bodies[static_cast<size_t>(k)];
  b.eom();
  Eigen::MatrixXd m = b.data.M;
  m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
  return {m, b.data.C, b.data.g};
}

}  // namespace aslb
