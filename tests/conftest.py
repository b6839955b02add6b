import functools
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
OFFICIAL = REPO.parent / "shared" / "reference" / "kinova_gen3_official"


@functools.cache
def _gen3():
    """The Gen3 model, built once per process.  Within a pytest session this is what a
    session fixture gives anyway; the mutation run (docs/mutation.md) forks one process
    per mutant from a process that already ran the tests, and the forks inherit it
    instead of rebuilding it (0.7 s, a third of a mutant's time)."""
    from kinova_splat.robot import RobotModel

    return RobotModel.gen3()


@pytest.fixture(scope="session")
def env():
    from kinova_splat.sim.shelf_env import ShelfEnv

    e = ShelfEnv()
    yield e
    e.close()


@pytest.fixture(scope="session")
def robot():
    r = _gen3()
    r.update(r.configuration("home"))
    return r
