"""The runnable examples in the docstrings."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import cableswing
import cableswing.modeling

# every module of the model stage and of the runtime's packages, and the package itself
MODULES = ["cableswing"] + sorted(
    m.name
    for pkg in (cableswing, cableswing.modeling)
    for m in pkgutil.walk_packages(pkg.__path__, f"{pkg.__name__}.")
    if not m.name.rsplit(".", 1)[-1].startswith("_") and ".cases" not in m.name
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
