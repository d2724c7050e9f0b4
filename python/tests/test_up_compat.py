"""The engine runs on both layouts of UP's contingent classes.

unified-planning 1.3 (what is installed) keeps `ContingentProblem` and `SensingAction` in
`unified_planning.model`; UP's development branch keeps them in the package
`unified_planning.model.contingent`. No release has the second layout yet, so these tests fake
it with stand-in modules, and check that nothing in `epicycle.up` takes the classes from
anywhere but `epicycle.up._compat`.
"""

from __future__ import annotations

import ast
import types
from pathlib import Path

import pytest

up = pytest.importorskip("unified_planning")
import epicycle.up
from epicycle.up import _compat

SOURCES = Path(epicycle.up.__file__).parent


def module(name: str, **classes: type) -> types.ModuleType:
    fake = types.ModuleType(name)
    for key, value in classes.items():
        setattr(fake, key, value)
    return fake


class NewProblem:
    """Stands in for the development branch's ContingentProblem."""


class NewSensing:
    """Stands in for the development branch's SensingAction."""


class OldProblem:
    """Stands in for 1.3's ContingentProblem."""


class OldSensing:
    """Stands in for 1.3's SensingAction."""


def test_the_development_layout_is_preferred_when_present():
    new = module(_compat.LAYOUTS[0], ContingentProblem=NewProblem, SensingAction=NewSensing)
    # The development branch's unified_planning.model no longer has the two classes.
    old = module(_compat.LAYOUTS[1], Problem=object)
    assert _compat.locate("ContingentProblem", [new, old]) is NewProblem
    assert _compat.locate("SensingAction", [new, old]) is NewSensing
    # Should it keep re-exports there too, the new package still wins.
    both = module(_compat.LAYOUTS[1], ContingentProblem=OldProblem, SensingAction=OldSensing)
    assert _compat.locate("SensingAction", [new, both]) is NewSensing


def test_the_release_layout_is_used_without_the_package():
    old = module(_compat.LAYOUTS[1], ContingentProblem=OldProblem, SensingAction=OldSensing)
    assert _compat.locate("ContingentProblem", [old]) is OldProblem
    # A contingent package without the class (a partial move) falls through to the next.
    partial = module(_compat.LAYOUTS[0], ContingentProblem=NewProblem)
    assert _compat.locate("SensingAction", [partial, old]) is OldSensing


def test_a_layout_without_the_classes_is_a_clear_import_error():
    with pytest.raises(ImportError, match="no SensingAction"):
        _compat.locate("SensingAction", [module("unified_planning.model")])


def test_the_installed_release_resolves_to_its_own_classes():
    import unified_planning.model as model

    names = [m.__name__ for m in _compat.layout_modules()]
    assert "unified_planning.model" in names
    if "unified_planning.model.contingent" not in names:  # 1.3
        assert _compat.ContingentProblem is model.ContingentProblem
        assert _compat.SensingAction is model.SensingAction
    problem = _compat.ContingentProblem("p")
    assert isinstance(problem, up.model.Problem)


def test_no_engine_module_takes_the_classes_from_elsewhere():
    offenders = []
    for path in sorted(SOURCES.glob("*.py")):
        if path.name == "_compat.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr in (
                "ContingentProblem",
                "SensingAction",
            ):
                offenders.append(f"{path.name}:{node.lineno} .{node.attr}")
            if isinstance(node, ast.ImportFrom) and node.module != "_compat":
                for alias in node.names:
                    if alias.name in ("ContingentProblem", "SensingAction"):
                        offenders.append(f"{path.name}:{node.lineno} import {alias.name}")
    assert not offenders, offenders
