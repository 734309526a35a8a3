"""Write the UR5 (+ parallel-jaw gripper) URDF from the DH table.

Our robot model is generated, not downloaded: every joint of the URDF is
placed with the fixed part of one standard DH factor, so pybullet's pose of
link ``tool0`` equals :func:`pptutor.sim.ur5_kinematics.fk` exactly. Link
``link_i`` is DH frame i-1 turned by theta_i about its z axis; the joint
that follows it carries the origin Tz(d_i) Tx(a_i) Rx(alpha_i), which in URDF
terms is ``xyz = (a_i, 0, d_i)``, ``rpy = (alpha_i, 0, 0)``.

Geometry is deliberately simple (cylinders and boxes) with masses from the
UR5's data sheet and solid-cylinder inertias. The gripper imitates a Robotiq
2F-85 (Gualtieri 2021, Sec. 4.3): 85 mm stroke, two prismatic fingers with
rubber-like pads. ``python -m pptutor.sim.ur5_urdf`` rewrites the files in
``assets/urdf/``; a test checks they are up to date.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from pptutor.paths import URDF
from pptutor.checks import boolean
from pptutor.sim.ur5_kinematics import A, ALPHA, D, JOINT_LOWER, JOINT_UPPER, VELOCITY_LIMIT

URDF_DIR = URDF   # assets/urdf
#: link masses (kg) of the UR5 (base, shoulder, upper arm, forearm, wrist 1-3)
MASSES = [4.0, 3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]
#: joint torque limits (N m)
EFFORT = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
#: gripper geometry (m), all along tool0's z (the approach axis)
PALM_LENGTH = 0.10          # flange to the finger roots
FINGER_LENGTH = 0.055       # pad length along the approach axis
PAD_THICKNESS = 0.012
PAD_WIDTH = 0.022
MAX_HALF_OPENING = 0.0425   # per finger: 85 mm stroke in total
#: tool-centre point: the middle of the pads, distance from tool0 along z (m)
TCP_OFFSET = PALM_LENGTH + 0.5 * FINGER_LENGTH
GRIPPER_MASS = 0.9


def _f(x: float) -> str:
    return f"{x:.9g}"


def _inertial(mass: float, xyz, radius: float, length: float, axis: str = "z") -> str:
    """Solid-cylinder inertia (kg m^2) about its centre, axis along ``axis``."""
    i_ax = 0.5 * mass * radius ** 2
    i_tr = mass * (3 * radius ** 2 + length ** 2) / 12.0
    ixx, iyy, izz = {"x": (i_ax, i_tr, i_tr), "y": (i_tr, i_ax, i_tr), "z": (i_tr, i_tr, i_ax)}[axis]
    x, y, z = xyz
    return (f'    <inertial><origin xyz="{_f(x)} {_f(y)} {_f(z)}"/><mass value="{_f(mass)}"/>'
            f'<inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" izz="{_f(izz)}"/></inertial>\n')


def _cyl(radius: float, length: float, xyz, rpy=(0.0, 0.0, 0.0), rgba: str = "0.7 0.7 0.75 1") -> str:
    o = f'<origin xyz="{" ".join(_f(v) for v in xyz)}" rpy="{" ".join(_f(v) for v in rpy)}"/>'
    g = f'<geometry><cylinder radius="{_f(radius)}" length="{_f(length)}"/></geometry>'
    return (f"    <visual>{o}{g}<material name=\"c{rgba.replace(' ', '_')}\"><color rgba=\"{rgba}\"/></material></visual>\n"
            f"    <collision>{o}{g}</collision>\n")


def _box(size, xyz, rgba: str = "0.2 0.2 0.2 1", friction: float | None = None) -> str:
    o = f'<origin xyz="{" ".join(_f(v) for v in xyz)}"/>'
    g = f'<geometry><box size="{" ".join(_f(v) for v in size)}"/></geometry>'
    s = (f"    <visual>{o}{g}<material name=\"b{rgba.replace(' ', '_')}\"><color rgba=\"{rgba}\"/></material></visual>\n"
         f"    <collision>{o}{g}</collision>\n")
    if friction is not None:
        s += (f'    <contact><lateral_friction value="{_f(friction)}"/><spinning_friction value="0.005"/>'
              f'<rolling_friction value="0.0"/><contact_cfm value="0.0"/><contact_erp value="0.9"/></contact>\n')
    return s


def _arm_links() -> list[str]:
    """Link bodies for base_link and link_1..link_6 (frames as in the module docstring)."""
    half_pi = np.pi / 2
    links = [f'  <link name="base_link">\n{_inertial(MASSES[0], (0, 0, 0), 0.075, 0.06)}'
             f'{_cyl(0.075, 0.06, (0, 0, 0.03), rgba="0.3 0.3 0.35 1")}  </link>\n']
    # link_1 (shoulder): column from the base to the shoulder axis
    links.append(f'  <link name="link_1">\n{_inertial(MASSES[1], (0, 0, D[0] - 0.01), 0.06, 0.07)}'
                 f'{_cyl(0.06, 0.07, (0, 0, D[0] - 0.025))}'
                 f'{_cyl(0.06, 0.12, (0, -0.05, D[0]), rpy=(half_pi, 0, 0))}  </link>\n')
    # link_2 (upper arm): along x to a2, offset +0.136 along the shoulder axis
    z2 = 0.136
    links.append(f'  <link name="link_2">\n{_inertial(MASSES[2], (A[1] / 2, 0, z2), 0.054, abs(A[1]), "x")}'
                 f'{_cyl(0.054, abs(A[1]) - 0.09, (A[1] / 2, 0, z2), rpy=(0, half_pi, 0), rgba="0.55 0.7 0.85 1")}'
                 f'{_cyl(0.06, 0.10, (A[1], 0, z2 - 0.02), rgba="0.55 0.7 0.85 1")}  </link>\n')
    # link_3 (forearm): along x to a3, near the plane z = 0.016
    z3 = 0.016
    links.append(f'  <link name="link_3">\n{_inertial(MASSES[3], (A[2] / 2, 0, z3), 0.045, abs(A[2]), "x")}'
                 f'{_cyl(0.042, abs(A[2]) - 0.10, (A[2] / 2, 0, z3), rpy=(0, half_pi, 0), rgba="0.55 0.7 0.85 1")}'
                 f'{_cyl(0.045, 0.08, (A[2], 0, 0.05))}  </link>\n')
    # link_4..6 (wrists): short columns along z to d4, d5, d6
    for i, (m, r) in enumerate(zip(MASSES[4:], (0.04, 0.04, 0.035)), start=4):
        d = D[i - 1]
        links.append(f'  <link name="link_{i}">\n{_inertial(m, (0, 0, d / 2), r, d)}'
                     f'{_cyl(r, max(d - 0.03, 0.02), (0, 0, d / 2 - 0.01 + 0.0 * i))}  </link>\n')
    return links


def _arm_joints() -> list[str]:
    joints = []
    for i in range(6):
        parent = "base_link" if i == 0 else f"link_{i}"
        # joint i+1 sits at DH frame i: origin = fixed part of factor i (for i >= 1)
        if i == 0:
            xyz, rpy = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        else:
            xyz, rpy = (A[i - 1], 0.0, D[i - 1]), (ALPHA[i - 1], 0.0, 0.0)
        joints.append(
            f'  <joint name="joint_{i + 1}" type="revolute"><parent link="{parent}"/><child link="link_{i + 1}"/>'
            f'<origin xyz="{" ".join(_f(v) for v in xyz)}" rpy="{" ".join(_f(v) for v in rpy)}"/>'
            f'<axis xyz="0 0 1"/><limit lower="{_f(JOINT_LOWER[i])}" upper="{_f(JOINT_UPPER[i])}" '
            f'effort="{_f(EFFORT[i])}" velocity="{_f(VELOCITY_LIMIT[i])}"/>'
            f'<dynamics damping="0.0" friction="0.0"/></joint>\n')
    joints.append(
        f'  <joint name="tool0_joint" type="fixed"><parent link="link_6"/><child link="tool0"/>'
        f'<origin xyz="{_f(A[5])} 0 {_f(D[5])}" rpy="{_f(ALPHA[5])} 0 0"/></joint>\n')
    return joints


def _gripper() -> str:
    """Palm fixed to tool0 and two prismatic fingers moving along +-y of tool0."""
    palm = (f'  <link name="gripper_palm">\n{_inertial(GRIPPER_MASS - 0.1, (0, 0, PALM_LENGTH / 2), 0.04, PALM_LENGTH)}'
            f'{_cyl(0.038, 0.04, (0, 0, 0.02), rgba="0.15 0.15 0.15 1")}'
            f'{_box((0.05, 0.125, PALM_LENGTH - 0.04), (0, 0, 0.04 + (PALM_LENGTH - 0.04) / 2))}  </link>\n'
            '  <joint name="palm_joint" type="fixed"><parent link="tool0"/><child link="gripper_palm"/>'
            '<origin xyz="0 0 0" rpy="0 0 0"/></joint>\n')
    parts = [palm]
    for name, sign in (("left", 1.0), ("right", -1.0)):
        pad = (0.0, sign * PAD_THICKNESS / 2, FINGER_LENGTH / 2)
        parts.append(
            f'  <link name="finger_{name}">\n{_inertial(0.05, pad, 0.01, FINGER_LENGTH)}'
            f'{_box((PAD_WIDTH, PAD_THICKNESS, FINGER_LENGTH), pad, rgba="0.1 0.1 0.1 1", friction=1.0)}  </link>\n'
            f'  <joint name="finger_{name}_joint" type="prismatic"><parent link="gripper_palm"/>'
            f'<child link="finger_{name}"/><origin xyz="0 0 {_f(PALM_LENGTH)}" rpy="0 0 0"/>'
            f'<axis xyz="0 {_f(sign)} 0"/><limit lower="0" upper="{_f(MAX_HALF_OPENING)}" effort="100" '
            f'velocity="0.15"/></joint>\n')
    tcp = ('  <link name="tcp"><inertial><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" '
           'iyz="0" izz="1e-7"/></inertial></link>\n'
           f'  <joint name="tcp_joint" type="fixed"><parent link="gripper_palm"/><child link="tcp"/>'
           f'<origin xyz="0 0 {_f(TCP_OFFSET)}"/></joint>\n')
    return "".join(parts) + tcp


def urdf_text(with_gripper: bool = True) -> str:
    """The URDF of the UR5 (DH frames as links), optionally with the gripper on tool0."""
    with_gripper = boolean("with_gripper", with_gripper)
    tool0 = ('  <link name="tool0"><inertial><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" '
             'iyy="1e-7" iyz="0" izz="1e-7"/></inertial></link>\n')
    name = "ur5_gripper" if with_gripper else "ur5"
    body = "".join(_arm_links()) + tool0 + "".join(_arm_joints()) + (_gripper() if with_gripper else "")
    return (f'<?xml version="1.0"?>\n<!-- generated by pptutor.sim.ur5_urdf from the UR5 DH table; '
            f'do not edit -->\n<robot name="{name}">\n{body}</robot>\n')


def urdf_path(with_gripper: bool = True) -> Path:
    """Path of the stored URDF file in ``assets/urdf/``."""
    with_gripper = boolean("with_gripper", with_gripper)
    return URDF_DIR / ("ur5_gripper.urdf" if with_gripper else "ur5.urdf")


def write_urdfs() -> list[Path]:
    """(Re)write both URDF files; return their paths."""
    URDF_DIR.mkdir(parents=True, exist_ok=True)
    out = []
    for g in (False, True):
        p = urdf_path(g)
        p.write_text(urdf_text(g))
        out.append(p)
    return out


if __name__ == "__main__":
    for path in write_urdfs():
        print(path)
