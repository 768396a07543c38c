// coop_common.native_ext: the toolkit's compiled Pinocchio (pybind11).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <casadi/config.h>
#include <pinocchio/config.hpp>

#include "sx_common.hpp"

namespace py = pybind11;

namespace {
py::str b(const std::string& s) { return py::str(s); }  // CasADi serialisation is ASCII
}  // namespace

PYBIND11_MODULE(native_ext, m) {
  m.doc() = "Compiled Pinocchio of aslb_coop: CasADi-typed algorithms (serialised Functions).";
  m.attr("pinocchio_version") = PINOCCHIO_VERSION;
  m.attr("casadi_version") = CASADI_VERSION_STRING;
  m.def("sx_aba", [](const std::string& a) { return b(aslb::sx_aba(a)); }, py::arg("model"));
  m.def("sx_crba", [](const std::string& a) { return b(aslb::sx_crba(a)); }, py::arg("model"));
  m.def("sx_rnea", [](const std::string& a) { return b(aslb::sx_rnea(a)); }, py::arg("model"));
  m.def("sx_nle", [](const std::string& a) { return b(aslb::sx_nle(a)); }, py::arg("model"));
  m.def("sx_gravity", [](const std::string& a) { return b(aslb::sx_gravity(a)); },
        py::arg("model"));
  m.def("sx_coriolis", [](const std::string& a) { return b(aslb::sx_coriolis(a)); },
        py::arg("model"));
  m.def(
      "sx_frames",
      [](const std::string& a, const std::vector<int>& frames, int ref) {
        py::list out;
        for (const auto& s : aslb::sx_frames(a, frames, ref)) out.append(b(s));
        return out;
      },
      py::arg("model"), py::arg("frames"), py::arg("reference"));
}
