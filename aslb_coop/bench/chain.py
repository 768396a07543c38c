"""A floating serial chain of ``n`` links split into ``k`` agents: how EoM cost grows with DoF.

The chain: a 2 kg base box, then ``n`` slender rods (1 kg, 0.2 m) joined by revolute joints
whose axes cycle z, y, x (a genuinely 3-D chain). The lumped model has ``6 + n`` DoF; split into
``k`` consecutive segments (``numpy.array_split``) by
:func:`aslb_coop.core.split.split_model` at the segment joints, agent ``a`` has ``6 + n_a``
DoF (its interface free flyer and its ``n_a`` joints).
"""

from __future__ import annotations

import numpy as np

from aslb_coop.errors import InputError

_AXES = ("0 0 1", "0 1 0", "1 0 0")
LINK_LENGTH = 0.2  # [m]
LINK_MASS = 1.0  # [kg]


def _inertial(mass: float, com_z: float, ixx: float, izz: float) -> str:
    return (f'<inertial><origin xyz="0 0 {com_z:.6g}" rpy="0 0 0"/><mass value="{mass:.6g}"/>'
            f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{ixx:.6g}" iyz="0" izz="{izz:.6g}"/>'
            "</inertial>")


def chain_urdf(n: int) -> str:
    """URDF text of the floating chain with ``n`` revolute joints ``j1..jn``."""
    if n < 1:
        raise InputError(f"a chain needs at least one link, got n={n}")
    r = 0.02
    rod_ixx = LINK_MASS * (3 * r**2 + LINK_LENGTH**2) / 12.0
    rod_izz = LINK_MASS * r**2 / 2.0
    parts = ['<robot name="chain">', f'<link name="base">{_inertial(2.0, 0.0, 0.02, 0.02)}</link>']
    for i in range(1, n + 1):
        parent = "base" if i == 1 else f"link{i - 1}"
        z = 0.05 if i == 1 else LINK_LENGTH
        parts.append(f'<link name="link{i}">'
                     f"{_inertial(LINK_MASS, LINK_LENGTH / 2, rod_ixx, rod_izz)}</link>")
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{i}"/><origin xyz="0 0 {z:.6g}" rpy="0 0 0"/>'
            f'<axis xyz="{_AXES[(i - 1) % 3]}"/>'
            '<limit lower="-3.14" upper="3.14" effort="100" velocity="10"/></joint>')
    parts.append("</robot>")
    return "".join(parts)


def chain_cuts(n: int, k: int) -> list[str]:
    """Cut joints splitting ``j1..jn`` into ``k`` consecutive segments (root: base + 1st)."""
    if not 1 <= k <= n:
        raise InputError(f"cannot split a chain of {n} links into {k} agents (need 1 <= k <= n)")
    segs = np.array_split(np.arange(1, n + 1), k)
    return [f"j{int(s[0])}" for s in segs[1:]]


def chain_split(n: int, k: int):
    """The chain of ``n`` links split into ``k`` agents by the split core (a ``CoopSplit``)."""
    import pinocchio as pin

    from aslb_coop.core.split import split_model

    model = pin.buildModelFromXML(chain_urdf(n), pin.JointModelFreeFlyer())
    return split_model(model, chain_cuts(n, k))
