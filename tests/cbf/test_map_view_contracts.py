"""The map view the rows read (mutation testing, issue 31): ``update`` installs the new
map, prior and intrinsics (as floats) and moves the version on, so that every row that
caches on ``(token, version)`` reads the new map; the perception row then renders with
those intrinsics."""

import numpy as np

from kinova_splat.cbf.barriers.perception import PerceptionBarrier
from kinova_splat.cbf.interface import MapView, StepContext
from tests.cbf.test_perception import U_TOWARD, prior_of, spread_prior


def test_update_installs_the_map_and_its_intrinsics(robot, shelf_map):
    prior = prior_of(*spread_prior(len(shelf_map)))
    w = MapView(shelf_map, prior)
    v0 = w.version
    sigma0 = w.max_sigma()
    K = [[200, 0, 40], [0, 200, 30], [0, 0, 1]]  # ints: stored as floats
    w.update(shelf_map, prior, K=K)
    assert w.version == v0 + 1
    assert w.K.dtype == np.float64
    np.testing.assert_array_equal(w.K, np.asarray(K, float))
    assert w.max_sigma() is not sigma0  # derived structures are rebuilt
    w.update(shelf_map, prior)  # no K: the last one stays
    assert w.version == v0 + 2
    np.testing.assert_array_equal(w.K, np.asarray(K, float))
    bar = PerceptionBarrier(robot)
    bar.compute(StepContext.at(robot, robot.configuration("home"), U_TOWARD, w))
    np.testing.assert_array_equal(bar.base_camera_K(), np.asarray(K, float))


def test_shared_structures_are_the_maps_own(shelf_map):
    w = MapView(shelf_map)
    tree, sigma = w.kdtree(), w.max_sigma()
    assert tree.n == len(shelf_map) and sigma.shape == (len(shelf_map),)
    np.testing.assert_array_equal(sigma, shelf_map.max_sigma())
    assert w.kdtree() is tree and w.max_sigma() is sigma  # cached within a version
