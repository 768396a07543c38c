// coop_common.native_ext: the toolkit's compiled Pinocchio (pybind11).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <casadi/config.h>
#include <pinocchio/config.hpp>

#include "distributed.hpp"
#include "eom_native.hpp"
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

  using aslb::AgentSpec;
  py::class_<AgentSpec>(m, "AgentSpec", "One agent of the distributed solve (see distributed.hpp).")
      .def(py::init<>())
      .def_readwrite("role", &AgentSpec::role)
      .def_readwrite("archive", &AgentSpec::archive)
      .def_readwrite("parent", &AgentSpec::parent)
      .def_readwrite("children", &AgentSpec::children)
      .def_readwrite("attach", &AgentSpec::attach)
      .def_readwrite("q_src", &AgentSpec::q_src)
      .def_readwrite("v_src", &AgentSpec::v_src)
      .def_readwrite("root_source", &AgentSpec::root_source)
      .def_readwrite("parent_joint", &AgentSpec::parent_joint)
      .def_readwrite("ie", &AgentSpec::ie)
      .def_readwrite("ie_mass", &AgentSpec::ie_mass)
      .def_readwrite("out_dst", &AgentSpec::out_dst)
      .def_readwrite("out_src", &AgentSpec::out_src);
  py::class_<aslb::DistributedNative>(m, "DistributedNative",
                                      "The exact distributed solve of a split, compiled.")
      .def(py::init<const std::string&, const std::vector<AgentSpec>&, int>(), py::arg("lumped"),
           py::arg("agents"), py::arg("threads") = 1)
      .def("solve", &aslb::DistributedNative::solve, py::arg("q"), py::arg("v"), py::arg("tau"),
           py::return_value_policy::copy)
      .def("time_solve", &aslb::DistributedNative::time_solve, py::arg("q"), py::arg("v"),
           py::arg("tau"), py::arg("n"))
      .def_property_readonly("threads", &aslb::DistributedNative::threads);
  m.def("time_aba", &aslb::time_aba, py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"),
        py::arg("n"));
  m.def("aba", &aslb::aba_native, py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"));
  py::class_<aslb::EomNative>(m, "EomNative",
                              "Lumped and per-agent EoM (crba, Coriolis, gravity), compiled.")
      .def(py::init<const std::vector<std::string>&, int>(), py::arg("models"),
           py::arg("threads") = 1)
      .def("set_state", &aslb::EomNative::set_state, py::arg("k"), py::arg("q"), py::arg("v"))
      .def("time_model", &aslb::EomNative::time_model, py::arg("k"), py::arg("n"))
      .def("time_agents", &aslb::EomNative::time_agents, py::arg("n"), py::arg("parallel"))
      .def("time_handoff", &aslb::EomNative::time_handoff, py::arg("n"))
      .def("terms", &aslb::EomNative::terms, py::arg("k"))
      .def("worker_share", &aslb::EomNative::worker_share)
      .def("handoff_timeouts", &aslb::EomNative::handoff_timeouts)
      .def("handoff_min", &aslb::EomNative::handoff_min)
      .def_property_readonly("threads", &aslb::EomNative::threads);
}
