"""The ground robots' camera pitch is refused at ±90° (issue 31, the survivors of
``_GroundBody._init_body``): straight down or up the camera's look-at frame degenerates,
so the open interval is the contract, and just inside it is accepted."""

import numpy as np
import pytest

from kinova_splat.errors import ParameterError
from kinova_splat.nav.ground import Bicycle, Unicycle


@pytest.mark.parametrize("cls", [Unicycle, Bicycle])
def test_camera_pitch_is_an_open_interval(cls):
    for bad in (np.pi / 2, -np.pi / 2, np.nan):
        with pytest.raises(ParameterError, match="^camera_pitch"):
            cls(camera_pitch=bad)
    for ok in (np.pi / 2 - 1e-6, -np.pi / 2 + 1e-6, 0.0):
        assert cls(camera_pitch=ok).camera_pitch == ok
