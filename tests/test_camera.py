"""Camera validation: typed errors naming the bad parameter."""

import numpy as np
import pytest

from kinova_splat.camera import Camera, intrinsics_from_fovy
from kinova_splat.errors import ParameterError, ShapeError

K = intrinsics_from_fovy(60, 32, 24)


@pytest.mark.parametrize("width, height, name", [(32.5, 24, "width"), (32, 23.9, "height")])
def test_non_integer_size_raises_parameter_error(width, height, name):
    with pytest.raises(ParameterError, match=name):
        Camera(K, width, height, np.eye(4))


@pytest.mark.parametrize(
    "width, height, name",
    [(0, 24, "width"), (32, -1, "height"), ("wide", 24, "width"), (True, 24, "width")],
)
def test_non_positive_or_non_numeric_size_raises_parameter_error(width, height, name):
    with pytest.raises(ParameterError, match=name):
        Camera(K, width, height, np.eye(4))


def test_integral_sizes_are_converted_to_int():
    cam = Camera(K, 32.0, np.int64(24), np.eye(4))
    assert (cam.width, cam.height) == (32, 24)
    assert type(cam.width) is int and type(cam.height) is int


@pytest.mark.parametrize("index, name", [((0, 0), "fx"), ((1, 1), "fy")])
@pytest.mark.parametrize("value", [0.0, -100.0])
def test_non_positive_focal_length_raises_parameter_error(index, name, value):
    bad = K.copy()
    bad[index] = value
    with pytest.raises(ParameterError, match=name):
        Camera(bad, 32, 24, np.eye(4))


def test_shapes_and_non_finite_intrinsics_stay_shape_errors():
    with pytest.raises(ShapeError, match="K"):
        Camera(K[:2], 32, 24, np.eye(4))
    bad = K.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ShapeError, match="K"):
        Camera(bad, 32, 24, np.eye(4))


def test_validate_catches_in_place_changes():
    cam = Camera(K, 32, 24, np.eye(4))
    assert cam.validate() is cam
    cam.width = 31.5
    with pytest.raises(ParameterError, match="width"):
        cam.validate()
    cam.width = 32
    cam.K[1, 1] = -1.0
    with pytest.raises(ParameterError, match="fy"):
        cam.validate()
