"""Fixtures and helpers shared by the test files."""
from __future__ import annotations

import importlib.util
import os
import sys
import tempfile
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parent.parent
# derived data on disk (planners.common.derived_cache): a fresh folder per test run, shared by its subprocesses
os.environ["GAIT_DESIGNER_CACHE"] = tempfile.mkdtemp(prefix="gait-designer-test-cache-")


def script_module(name: str) -> ModuleType:
    """Import ``scripts/<name>.py`` (the repository's scripts are not part of the package)."""
    if name in sys.modules:
        return sys.modules[name]
    scripts = str(ROOT / "scripts")
    if scripts not in sys.path:            # the scripts import each other by their file names
        sys.path.append(scripts)
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


# --- shared fixtures: robots are loaded once per test session ---


@pytest.fixture(scope="session")
def mk3():
    """The shipped Mk.3 model (12 DOF, the designer's default robot)."""
    from gait_designer.robots import load_robot

    return load_robot("mk3")


@pytest.fixture(scope="session")
def mk4():
    """The shipped Mk.4 model (23 DOF, strategy IV's robot)."""
    from gait_designer.robots import load_robot

    return load_robot("mk4")


@pytest.fixture(scope="session")
def hoap1():
    """The HOAP-1 model of the Kurazume paper."""
    from gait_designer.robots import load_robot

    return load_robot("hoap1")


# --- the designer's server with the toy planner (fast plans), one per test ---


@pytest.fixture
def toy_server(monkeypatch):
    """A designer on mk3 with the toy planner, planning in threads (no child processes)."""
    from gait_designer.app.server import start_server
    from gait_designer.testing import toy_planner

    toy_planner.install(monkeypatch)
    designer = start_server(robot="mk3", planner="toy", port=0, processes=False)
    yield designer
    designer.stop()


def wait_until(predicate, timeout: float = 20.0) -> None:
    """Poll ``predicate`` until it holds; fail after ``timeout`` seconds."""
    import time

    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out waiting"
        time.sleep(0.01)
