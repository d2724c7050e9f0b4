"""The package's surface: exports, version, type information."""

from __future__ import annotations

from pathlib import Path

import epicycle
import epicycle._native as native


def test_every_export_exists() -> None:
    for name in epicycle.__all__:
        assert hasattr(epicycle, name), name
    for name in native.__all__:
        assert hasattr(native, name), name


def test_version_matches_the_workspace() -> None:
    root = Path(__file__).resolve().parents[2]
    cargo = (root / "Cargo.toml").read_text()
    assert f'version = "{epicycle.__version__}"' in cargo


def test_typed_package() -> None:
    package = Path(epicycle.__file__).parent
    assert (package / "py.typed").exists() and (package / "_native.pyi").exists()


def test_exception_tree() -> None:
    assert issubclass(epicycle.ParseError, epicycle.InputError)
    assert issubclass(epicycle.GroundError, epicycle.InputError)
    for error in (epicycle.InputError, epicycle.PlanFormatError, epicycle.UnsupportedError,
                  epicycle.ConfigError, epicycle.SimulationError):
        assert issubclass(error, epicycle.EpicycleError)
    assert issubclass(epicycle.ConfigError, ValueError)
    e = epicycle.ParseError("text", [])
    assert str(e) == "text" and e.diagnostics == [] and e.errors == []
