"""``aslb-coop check ROBOT``: coupled agents vs lumped ABA/RNEA on random states (exit 0 = pass)."""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    from aslb_coop.cli.split import add_robot_args

    add_robot_args(p)
    p.add_argument("--samples", type=int, default=20, help="random states (default 20)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--method", default="proxqp_sparse",
                   choices=["proxqp_sparse", "proxqp_dense", "kkt_sparse", "kkt_dense",
                            "distributed"],
                   help="coupled-dynamics solver (default proxqp_sparse)")
    p.add_argument("--json", action="store_true", help="print the certificate as JSON")


def _aslb_certificate(args: argparse.Namespace):
    """The ASLB certificate (closed 5R loops, passive joints reduced), or None for other robots
    or explicit cuts."""
    if args.robot != "aslb" or args.cut:
        return None
    from aslb_coop.robots.aslb.certificate import certify_aslb

    return certify_aslb(samples=args.samples, seed=args.seed, method=args.method)


def run(args: argparse.Namespace) -> int:
    import json
    import warnings

    from aslb_coop.core.certificate import certify
    from aslb_coop.errors import InputError
    from aslb_coop.robots.loading import MeshWarning

    if args.samples < 1:
        raise InputError(f"--samples must be >= 1, got {args.samples}")
    cert = _aslb_certificate(args)
    if cert is None:
        from aslb_coop.cli.split import load_split

        robot, split = load_split(args)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MeshWarning)
            cert = certify(robot.model, cuts=args.cut, samples=args.samples, seed=args.seed,
                           method=args.method)
        cert.robot = robot.name
    if args.json:
        print(json.dumps(cert.to_dict(), indent=2))
    else:
        verdict = "PASS" if cert.passed else "FAIL"
        sizes = ", ".join(f"{a['name']} nv={a['nv']}" for a in cert.agents)
        print(f"{verdict} {cert.robot}: lumped nv={cert.lumped_nv}, {len(cert.agents)} agents "
              f"({sizes})")
        print(f"  max |ddq - ABA|        = {cert.max_accel_error:.3e}")
        print(f"  max |W - RNEA wrench|  = {cert.max_wrench_error:.3e}")
        print(f"  {cert.samples} samples, seed {cert.seed}, tolerance {cert.tolerance:g}")
    return 0 if cert.passed else 1
