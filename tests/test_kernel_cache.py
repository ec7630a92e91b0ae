"""The kernel cache's stamp covers the project modules a kernel imports, so editing one recompiles it."""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

from numba.core.dispatcher import Dispatcher

import swarm_env
from swarm_env import agents, kernel_cache


def _cached_kernels() -> list[Dispatcher]:
    """Every cached numba kernel defined in the project's modules."""
    kernels = []
    for package in (swarm_env, agents):
        for info in pkgutil.walk_packages(package.__path__, f"{package.__name__}."):
            module = importlib.import_module(info.name)
            kernels.extend(
                value for value in vars(module).values()
                if isinstance(value, Dispatcher) and value.py_func.__module__ == module.__name__
                and value._cache.__class__.__name__ == "FunctionCache"
            )  # fmt: skip
    return kernels


def test_every_cached_kernel_is_stamped_with_its_project_imports():
    kernels = _cached_kernels()
    assert len(kernels) >= 30
    for kernel in kernels:
        locator = kernel._cache._impl._locator
        assert isinstance(locator, kernel_cache.LOCATORS), kernel.py_func.__qualname__
        assert locator.get_source_stamp() == kernel_cache.stamp(Path(kernel.py_func.__code__.co_filename))


def test_a_controller_kernel_is_stamped_with_its_constants_and_inlined_helpers():
    files = kernel_cache.dependencies(kernel_cache.ROOT / "agents" / "transporter_kernels.py")
    names = {file.relative_to(kernel_cache.ROOT).as_posix() for file in files}
    assert {"agents/transporter_rules.py", "agents/perception.py", "swarm_env/compiled.py"} <= names
    assert "swarm_env/simulator.py" not in names, "a package's __init__ counts only when a name comes from it"


def test_the_stamp_changes_with_an_imported_module_and_not_with_others(tmp_path):
    package = tmp_path / "agents"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "kernel.py").write_text(
        "from swarm_env.agents.rules import LIMIT\nfrom swarm_env.agents import helpers\n"
    )
    (package / "rules.py").write_text("LIMIT = 1.0\n")
    (package / "helpers.py").write_text("from swarm_env.agents.deeper import SCALE\n")
    (package / "deeper.py").write_text("SCALE = 2.0\n")
    (package / "unrelated.py").write_text("OTHER = 3.0\n")
    kernel = package / "kernel.py"
    before = kernel_cache.stamp(kernel, tmp_path)
    assert [name for name, _ in before] == [f"agents/{m}.py" for m in ("deeper", "helpers", "kernel", "rules")]
    (package / "unrelated.py").write_text("OTHER = 4.0\n")
    assert kernel_cache.stamp(kernel, tmp_path) == before
    (package / "deeper.py").write_text("SCALE = 2.25\n")  # a new size too: file times may not have moved
    after = kernel_cache.stamp(kernel, tmp_path)
    assert after != before
    (package / "rules.py").write_text("LIMIT = 1.75\n")
    assert kernel_cache.stamp(kernel, tmp_path) != after


def test_a_read_only_install_falls_back_to_the_user_cache_with_the_same_stamp(monkeypatch, tmp_path):
    """Where ``__pycache__`` cannot be written, numba caches in the user's folder: that locator stamps a
    project kernel the same way, and none of ours claims a file outside the project."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    kernel = _cached_kernels()[0]
    source = kernel.py_func.__code__.co_filename
    locator = kernel_cache.UserWideLocator.from_function(kernel.py_func, source)
    assert str(tmp_path) in locator.get_cache_path()
    assert locator.get_source_stamp() == kernel_cache.stamp(Path(source))
    outside = importlib.import_module("numba.np.npyfuncs")
    assert all(cls.from_function(_cached_kernels, outside.__file__) is None for cls in kernel_cache.LOCATORS)
