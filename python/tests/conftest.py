"""The references the tests compare against: ale-py 0.12.1 through Gymnasium."""

import ale_py
import gymnasium
import pytest

gymnasium.register_envs(ale_py)


@pytest.fixture(autouse=True, scope="session")
def _pinned_references():
    assert ale_py.__version__ == "0.12.1", f"the references are ale-py 0.12.1, not {ale_py.__version__}"
