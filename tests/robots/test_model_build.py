"""The URDF reduction of the model generators, against analytic values."""

from __future__ import annotations

import textwrap

import mujoco
import numpy as np
import pytest

from coexistence.robots.model_build.mjcf_writer import ActuatorGains, RobotMjcf, to_xml
from coexistence.robots.model_build.urdf_tree import (
    Inertia,
    combine,
    matrix_to_quat,
    reduce_urdf,
    rpy_matrix,
)

URDF = textwrap.dedent("""
    <robot name="toy">
      <link name="base"><inertial><mass value="2"/><origin xyz="0 0 0"/>
        <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="plate"><inertial><mass value="1"/><origin xyz="0 0 0"/>
        <inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="arm"><inertial><mass value="0.5"/><origin xyz="0 0 -0.1"/>
        <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="tip"/>
      <joint name="weld" type="fixed"><parent link="base"/><child link="plate"/>
        <origin xyz="0.3 0 0"/></joint>
      <joint name="hinge" type="revolute"><parent link="plate"/><child link="arm"/>
        <origin xyz="0 0 -0.2" rpy="0 0 1.5707963"/><axis xyz="0 1 0"/>
        <limit lower="-1" upper="1" effort="5" velocity="3"/></joint>
      <joint name="tipj" type="fixed"><parent link="arm"/><child link="tip"/>
        <origin xyz="0 0 -0.2"/></joint>
    </robot>
""")


def test_fixed_link_is_merged_with_the_parallel_axis_theorem(tmp_path):
    path = tmp_path / "toy.urdf"
    path.write_text(URDF)
    root = reduce_urdf(path, sites={"tip_site": "tip"})
    # base (2 kg at 0) + point mass plate (1 kg at x = 0.3): CoM at x = 0.1
    assert root.inertia.mass == pytest.approx(3.0)
    np.testing.assert_allclose(root.inertia.com, [0.1, 0, 0], atol=1e-12)
    # Iyy = 0.1 + 2 * 0.1^2 + 1 * 0.2^2, Ixx unchanged (masses on the x axis)
    assert root.inertia.inertia[1, 1] == pytest.approx(0.1 + 0.02 + 0.04)
    assert root.inertia.inertia[0, 0] == pytest.approx(0.1)
    (arm,) = root.children
    np.testing.assert_allclose(arm.pose[:3, 3], [0.3, 0, -0.2], atol=1e-12)
    np.testing.assert_allclose(arm.sites["tip_site"][:3, 3], [0, 0, -0.2], atol=1e-12)
    assert arm.joint is not None and arm.joint.upper == 1.0


def test_written_mjcf_compiles_with_the_urdf_mass(tmp_path):
    path = tmp_path / "toy.urdf"
    path.write_text(URDF)
    root = reduce_urdf(path)
    xml = to_xml(RobotMjcf("toy", root, 1.0, {"hinge": ActuatorGains(10.0, 1.0)}, geoms=()))
    model = mujoco.MjModel.from_xml_string(xml)
    assert model.body_subtreemass[1] == pytest.approx(3.5)
    assert model.nu == 1 and model.actuator(0).name == "hinge"


def test_combine_of_one_part_is_identity():
    part = Inertia(2.0, np.array([0.1, 0.2, 0.3]), np.diag([1.0, 2.0, 3.0]))
    merged = combine([part])
    np.testing.assert_allclose(merged.inertia, part.inertia)


def test_quaternion_round_trip():
    rng = np.random.default_rng(0)
    for rpy in rng.uniform(-3, 3, size=(20, 3)):
        rot = rpy_matrix(rpy)
        back = np.zeros(9)
        mujoco.mju_quat2Mat(back, matrix_to_quat(rot))
        np.testing.assert_allclose(back.reshape(3, 3), rot, atol=1e-9)
