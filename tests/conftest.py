import os

os.environ.setdefault("MUJOCO_GL", "egl")
# the stand-in robots the tasks were first tuned on live here as test fixtures (found by name)
os.environ.setdefault("STUDIO_ROBOTS_PATH", os.path.join(os.path.dirname(__file__), "fixtures", "robots"))

import textwrap
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from studio.robot import RobotSpec, list_robots, load_robot

ROBOTS = list_robots()


def wait_until(pred: Callable[[], object], timeout: float = 10.0) -> bool:
    """Poll ``pred`` every 20 ms until it is true (True) or ``timeout`` seconds pass (False)."""
    t_end = time.time() + timeout
    while time.time() < t_end:
        if pred():
            return True
        time.sleep(0.02)
    return False


def edited_task(tmp: Path, task: str, old: str, new: str, name: str = "t") -> Path:
    """``scenes/<task>/task.toml`` with ``old`` (which must be there) replaced by ``new``, written
    as ``tmp/<name>/task.toml``; returns ``tmp``, the scenes folder to load it from."""
    from studio.sim import SCENES_DIR

    text = (SCENES_DIR / task / "task.toml").read_text()
    assert old in text, f"{old!r} is not in {task}'s task.toml"
    (tmp / name).mkdir(exist_ok=True)
    (tmp / name / "task.toml").write_text(text.replace(old, new))
    return tmp


@pytest.fixture(scope="session", params=ROBOTS)
def spec(request: pytest.FixtureRequest) -> RobotSpec:
    return load_robot(request.param)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


TINY_XML = """
<mujoco model="tiny">
  <compiler angle="radian"/>
  <worldbody>
    <body name="base_link">
      <geom type="box" pos="0 0 0.5" size="0.1 0.1 0.5" mass="5"/>
      <body name="anchor_link" pos="0 0 1.1"><site name="anchor"/></body>
      <body name="neck_link" pos="0 0 1.0">
        <joint name="neck_yaw_joint" axis="0 0 1" range="-1 1"/>
        <geom type="sphere" size="0.05" mass="0.5"/>
        <site name="cam" pos="0.05 0 0"/>
      </body>
      {arms}
    </body>
  </worldbody>
</mujoco>
"""

TINY_ARM = """
      <body name="{s}_a" pos="0 {y} 0.9">
        <joint name="{s}_a_joint" axis="0 1 0" range="-2 2"/>
        <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02" mass="0.5"/>
        <body name="{s}_b" pos="0.2 0 0">
          <joint name="{s}_b_joint" axis="0 0 1" range="-2 2"/>
          <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02" mass="0.5"/>
          <body name="{s}_c" pos="0.2 0 0">
            <joint name="{s}_c_joint" axis="1 0 0" range="-2 2"/>
            <geom type="box" size="0.02 0.03 0.01" mass="0.2"/>
            <site name="{s}_ee"/>
            <body name="{s}_f1" pos="0.03 0.01 0">
              <joint name="{s}_grip_joint" type="slide" axis="0 1 0" range="0 0.03"/>
              <geom type="box" size="0.01 0.003 0.01" mass="0.02"/>
              <site name="{s}_p1"/>
            </body>
            <body name="{s}_f2" pos="0.03 -0.01 0">
              <joint name="{s}_grip2_joint" type="slide" axis="0 -1 0" range="0 0.03"/>
              <geom type="box" size="0.01 0.003 0.01" mass="0.02"/>
              <site name="{s}_p2"/>
            </body>
          </body>
        </body>
      </body>
"""

TINY_TOML = """
name = "tiny"
action = ["arm", "hand", "neck"]
[groups]
arm = ["{side}_a_joint", "{side}_b_joint", "{side}_c_joint"]
hand = ["{side}_grip_joint"]
neck = ["neck_yaw_joint"]
[arm]
ee_site = "{side}_ee"
anchor_site = "anchor"
[hand]
kind = "gripper"
base_site = "{side}_ee"
alpha = 0.5
vectors = [{ robot = ["{side}_p1", "{side}_p2"], human = ["thumb-tip", "index-finger-tip"], mode = "length" }]
coupling = [{ joint = "{side}_grip2_joint", source = "{side}_grip_joint", ratio = 1.0 }]
[neck]
camera_site = "cam"
[camera]
site = "cam"
baseline = 0.06
width = 64
height = 48
fovy_deg = 60.0
[limits.velocity]
arm = 2.0
hand = 0.2
neck = 2.0
[gains]
arm = { kp = 50.0, kv = 5.0 }
hand = { kp = 50.0, kv = 2.0 }
neck = { kp = 10.0, kv = 1.0 }
[home]
"{side}_a_joint" = 0.3
"""


def write_tiny_robot(folder: Path, toml: str = TINY_TOML, xml: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    arms = TINY_ARM.format(s="left", y=0.15) + TINY_ARM.format(s="right", y=-0.15)
    (folder / "robot.xml").write_text(xml if xml is not None else TINY_XML.replace("{arms}", arms))
    (folder / "robot.toml").write_text(textwrap.dedent(toml))
    return folder


@pytest.fixture
def tiny_robot(tmp_path: Path) -> Path:
    return write_tiny_robot(tmp_path / "tiny")
