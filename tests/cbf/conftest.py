import pytest


@pytest.fixture(scope="session")
def shelf_map(env):
    """Ground-truth map of the shelf scene (moderate density)."""
    from kinova_splat.sim.ground_truth import sample_scene_gaussians

    return sample_scene_gaussians(env.model, env.scene_geoms, density=2000)
