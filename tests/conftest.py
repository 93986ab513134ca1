import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_scene(rng, height, width, channels=3):
    alpha = rng.random((height, width)).astype(np.float32)
    fg = rng.random((height, width, channels)).astype(np.float32)
    bg = rng.random((height, width, channels)).astype(np.float32)
    return alpha, fg, bg
