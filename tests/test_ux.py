"""A new user's rough edges (issue 14): each one a test of what the user sees."""
from __future__ import annotations

import builtins
import sys

import numpy as np
import pytest

import sepp_net
from sepp_net import cli
from sepp_net.errors import UserError
from sepp_net.result import Result

LEAKY_PARTS = "docs/examples/leaky_parts.py"


def small_result() -> Result:
    t = np.array([0.0, 0.5, 1.0])
    return Result(t, {"x": 2 * t}, {}, ["x"], names=["x"])


def test_to_dataframe_is_indexed_by_time():
    """res.to_dataframe() has time as its index, not as a column: df.loc[0.5, "x"] = 2 * 0.5."""
    pytest.importorskip("pandas")
    df = small_result().to_dataframe()
    assert df.index.name == "time" and list(df.columns) == ["x"]
    assert df.loc[0.5, "x"] == 1.0


def test_to_dataframe_without_pandas_says_which_extra(monkeypatch):
    """Without pandas the message names the extra, not a bare ModuleNotFoundError."""
    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ModuleNotFoundError("No module named 'pandas'", name="pandas")
        return real_import(name, *args, **kwargs)
    monkeypatch.delitem(sys.modules, "pandas", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(UserError, match=r"sepp-net\[pandas\]"):
        small_result().to_dataframe()


def test_components_import_lists_a_custom_type(capsys):
    """`sepp-net components TYPE --import parts.py` describes a type defined in that file."""
    assert cli.main(["components", "custom.LaminarLeak", "--import", LEAKY_PARTS]) == 0
    out = capsys.readouterr().out
    assert out.startswith("custom.LaminarLeak") and "leak conductance" in out


def test_components_import_missing_file_is_exit_2(capsys):
    """A parts file that does not exist: one line naming it, exit 2, no traceback."""
    assert cli.main(["components", "--import", "no_such_parts.py"]) == 2
    err = capsys.readouterr().err
    assert "no_such_parts.py" in err and "not found" in err and "Traceback" not in err
