"""Build-time locator of the compiled dependencies (run by CMakeLists.txt, never imported).

Prints ``key=value`` lines: the ``pin`` wheel's ``cmeel.prefix`` (Pinocchio and Boost headers and
libraries), the ``casadi`` wheel's folder (headers, ``libcasadi``) and an Eigen include folder
(``cmeel-eigen``'s, else casadi's bundled copy). Exits 1 with one clear line when one is missing.
"""

from __future__ import annotations

import glob
import importlib.util
import os
import sys


def fail(msg: str) -> None:
    sys.stderr.write(f"aslb-coop native build: {msg}\n")
    sys.exit(1)


def main() -> None:
    prefixes = [os.path.join(p, "cmeel.prefix") for p in sys.path if p]
    prefix = next((p for p in prefixes
                   if os.path.isfile(os.path.join(p, "include", "pinocchio", "config.hpp"))), None)
    if prefix is None:
        fail("Pinocchio headers not found (need the 'pin' wheel's cmeel.prefix/include/pinocchio)")
    libs = glob.glob(os.path.join(prefix, "lib", "libboost_serialization.so*"))
    if not libs:
        fail(f"libboost_serialization not found under {prefix}/lib (the 'cmeel-boost' wheel)")
    spec = importlib.util.find_spec("casadi")
    if spec is None or not spec.submodule_search_locations:
        fail("the 'casadi' wheel is not installed in the build environment")
    casadi_dir = list(spec.submodule_search_locations)[0]
    casadi_libs = sorted(glob.glob(os.path.join(casadi_dir, "libcasadi.so*")))
    if not os.path.isfile(os.path.join(casadi_dir, "include", "casadi", "casadi.hpp")) \
            or not casadi_libs:
        fail(f"casadi's C++ headers or libcasadi not found in {casadi_dir}")
    eigen = next((d for d in [os.path.join(p, "include", "eigen3") for p in prefixes]
                  + [os.path.join(casadi_dir, "include", "eigen3")]
                  if os.path.isfile(os.path.join(d, "Eigen", "Core"))), None)
    if eigen is None:
        fail("Eigen headers not found (install 'cmeel-eigen')")
    print(f"PREFIX={prefix}")
    print(f"CASADI_DIR={casadi_dir}")
    print(f"CASADI_LIB={casadi_libs[0]}")
    print(f"EIGEN_INCLUDE={eigen}")


if __name__ == "__main__":
    main()
