import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
OFFICIAL = REPO.parent / "shared" / "reference" / "kinova_gen3_official"


@pytest.fixture(scope="session")
def env():
    from kinova_splat.sim.shelf_env import ShelfEnv

    e = ShelfEnv()
    yield e
    e.close()


@pytest.fixture(scope="session")
def robot():
    from kinova_splat.robot import RobotModel

    return RobotModel.gen3()
