// Median wall time of repeated calls, for the benchmarks timed inside C++.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace coop_native {

// Median over max(n, 1) calls of f() [ns].
template <typename F>
double median_ns(int n, F&& f) {
  std::vector<double> t(static_cast<size_t>(std::max(n, 1)));
  for (auto& ti : t) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ti = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  }
  std::nth_element(t.begin(), t.begin() + static_cast<long>(t.size() / 2), t.end());
  return t[t.size() / 2];
}

}  // namespace coop_native
