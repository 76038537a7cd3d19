"""The runnable examples in the docstrings."""
from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import cableswing.modeling
import cableswing.runtime

MODULES = [f"{pkg.__name__}.{m.name}" for pkg in (cableswing.modeling, cableswing.runtime)
           for m in pkgutil.iter_modules(pkg.__path__) if not m.name.startswith("_")]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
