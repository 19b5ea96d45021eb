import pytest

from sphflow.config import run_spec


@pytest.fixture
def spec_for():
    """RunSpec from command-line style overrides, e.g. spec_for("scene=hydrostatic")."""
    return lambda *overrides: run_spec(overrides)
