"""Contracts of the barrier interface's shared objects (``cbf/interface.py``): what a barrier
may rely on when it reads the :class:`MapView` and builds a :class:`StepContext`, and the
dense grid index's refusal of a cell it cannot use.  Written against mutants that the
barrier tests could not tell apart (docs/mutation.md, sixth pass)."""

import numpy as np
import pytest

from kinova_splat.cbf.interface import MapView, StepContext
from kinova_splat.cbf.spatial_index import GaussianGridIndex
from kinova_splat.errors import ShapeError


def test_map_view_keeps_the_intrinsics_as_floats():
    K = [[100, 0, 40], [0, 100, 30], [0, 0, 1]]  # integers, as a user may write them
    view = MapView(K=K)
    assert view.K is not None and view.K.dtype == np.float64
    np.testing.assert_array_equal(view.K, np.asarray(K, float))
    assert MapView().K is None


def test_map_view_version_counts_the_updates_from_zero():
    view = MapView()
    assert view.version == 0
    view.update(view.gmap)
    view.update(view.gmap)
    assert view.version == 2


def test_shared_builds_once_per_key_and_a_tag_keeps_only_its_newest_key():
    view = MapView()
    built = []

    def build(name):
        def f():
            built.append(name)
            return name

        return f

    assert view.shared("a", build("a"), tag="cells") == "a"
    assert view.shared("a", build("a"), tag="cells") == "a"
    assert built == ["a"]  # cached
    view.shared("b", build("b"), tag="cells")  # replaces a under the same tag
    view.shared("a", build("a"), tag="cells")  # so a is built again
    assert built == ["a", "b", "a"]
    # untagged keys are never evicted by a tag
    view.shared("k", build("k"))
    view.shared("c", build("c"), tag="cells")
    view.shared("k", build("k"))
    assert built.count("k") == 1
    # an update forgets everything
    view.update(view.gmap)
    view.shared("k", build("k"))
    assert built.count("k") == 2


def test_two_tags_may_share_a_key():
    """Tags are independent: a key cached under one tag is reused under another, and it
    is evicted when the tag that recorded it moves on."""
    view = MapView()
    view.shared("x", lambda: 1, tag="t1")
    view.shared("x", lambda: 1, tag="t2")  # cached already: t2 does not record x
    view.shared("y", lambda: 2, tag="t1")  # evicts x
    view.shared("x", lambda: 3, tag="t2")  # x rebuilt under t2
    view.shared("z", lambda: 4, tag="t1")  # evicts y
    assert view.shared("z", lambda: 5, tag="t1") == 4
    view.shared("w", lambda: 6, tag="t2")  # evicts x
    assert view.shared("x", lambda: 7) == 7


def test_step_context_at_gives_a_float_command_and_a_map_view(robot):
    q = robot.configuration("home")
    ctx = StepContext.at(robot, q)
    assert isinstance(ctx.world, MapView)
    assert ctx.u_ref.shape == (robot.nu,) and ctx.u_ref.dtype == np.float64
    assert not ctx.u_ref.any()
    ctx = StepContext.at(robot, q, u_ref=[1] * robot.nu)
    assert ctx.u_ref.dtype == np.float64
    np.testing.assert_array_equal(ctx.u_ref, np.ones(robot.nu))
    view = MapView()
    assert StepContext.at(robot, q, world=view).world is view
    np.testing.assert_allclose(ctx.robot.q, q)


@pytest.mark.parametrize("n", [0, 5])
def test_grid_index_refuses_a_cell_of_zero_even_for_an_empty_map(n):
    pts = np.random.default_rng(0).uniform(0, 1, (n, 3))
    with pytest.raises(ShapeError):
        GaussianGridIndex(pts, np.full(n, 0.01), cell=0.0)
