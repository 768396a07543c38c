// CasADi-typed Pinocchio: shared helpers of the SX translation units.
// Every sx_*.cpp instantiates ONE algorithm on casadi::SX and returns serialised
// casadi::Function strings (no ABI coupling with casadi's Python module).
#pragma once

#include <casadi/casadi.hpp>
#include <pinocchio/autodiff/casadi.hpp>  // must precede the other Pinocchio headers
#include <pinocchio/multibody.hpp>

#include "archive.hpp"

#include <string>
#include <vector>

namespace aslb {

using SX = casadi::SX;
using ADModel = pinocchio::ModelTpl<SX>;
using ADData = pinocchio::DataTpl<SX>;
using ADVector = Eigen::Matrix<SX, Eigen::Dynamic, 1>;
using ADMatrix = Eigen::Matrix<SX, Eigen::Dynamic, Eigen::Dynamic>;

/// The model of ``archive`` cast to SX.
ADModel sx_model(const std::string& archive);

/// A column of fresh SX symbols and its Eigen copy.
struct SymVec {
  SX sym;
  ADVector eig;
  SymVec(const std::string& name, int n);
};

/// Eigen (SX) -> casadi SX matrix.
template <typename Derived>
SX to_sx(const Eigen::MatrixBase<Derived>& m) {
  SX out(m.rows(), m.cols());
  pinocchio::casadi::copy(m, out);
  return out;
}

/// The serialised string of ``casadi::Function(name, in, out, in_names, out_names, {cse})``.
std::string serialise(const std::string& name, const std::vector<SX>& in,
                      const std::vector<SX>& out, const std::vector<std::string>& in_names,
                      const std::vector<std::string>& out_names);

// One entry point per algorithm (each in its own translation unit).
std::string sx_aba(const std::string& archive);
std::string sx_crba(const std::string& archive);
std::string sx_rnea(const std::string& archive);
std::string sx_nle(const std::string& archive);
std::string sx_gravity(const std::string& archive);
std::string sx_coriolis(const std::string& archive);
std::vector<std::string> sx_frames(const std::string& archive, const std::vector<int>& frames,
                                   int reference);

}  // namespace aslb
