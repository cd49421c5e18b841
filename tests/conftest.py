"""Shared fixtures."""
import pytest

from records import short_stand


@pytest.fixture(scope="session")
def stand_until(tmp_path_factory):
    """``stand_until(t_end)``: the path of the stand cut at ``t_end`` s (see
    :func:`records.short_stand`)."""
    folder = tmp_path_factory.mktemp("short_stand")
    return lambda t_end: short_stand(folder, t_end)
