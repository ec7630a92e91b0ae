"""numba's on-disk kernel cache, made to notice edits to the project modules a kernel depends on.

numba stamps a cached kernel with a hash of the one file that defines it.
A kernel also bakes in, at compile time, the constants it reads from other
modules (a controller's tuning constants in ``agents/*_rules.py``, say) and
the helpers it inlines (``swarm_env/compiled.py``, ``agents/perception.py``).
After an edit to one of those, the stale kernel would load from the cache
and quietly disagree with its numpy reference. So for kernels defined in
this project (``swarm_env`` and its controllers, ``swarm_env.agents``) the stamp here covers the
defining file and every project module it imports, directly or through
other project modules; an edit to any of them recompiles the kernel on its
next use.

Importing this module registers the stamp with numba; ``swarm_env`` imports
it before any module that defines a kernel.
"""

from __future__ import annotations

import ast
import functools
import hashlib
from pathlib import Path
from typing import Any

from numba.core import caching

FOLDERS = ("swarm_env", "agents")
"""The folders under :data:`ROOT` whose kernels are stamped by their imports: the ``swarm_env`` package
and the controllers, ``swarm_env.agents``, whose sources sit in the repository's top-level ``agents/``
(and inside ``swarm_env/`` once installed from a wheel)."""
ROOT = Path(__file__).resolve().parent.parent
"""The folder holding those folders (the repository, or site-packages when installed)."""
SUBPACKAGES = ("agents", "train")
"""The ``swarm_env`` subpackages whose sources sit at the repository's top level."""


def _module_file(name: str, root: Path) -> Path | None:
    """The source file of project module ``name`` under ``root``, or None when it is not one.

    ``swarm_env.agents.x`` is ``root/agents/x.py`` in the repository and ``root/swarm_env/agents/x.py``
    in a wheel's install; both are tried."""
    parts = name.split(".")
    if parts[0] != "swarm_env":
        return None
    bases = [root.joinpath(*parts)]
    if len(parts) > 1 and parts[1] in SUBPACKAGES:
        bases.append(root.joinpath(*parts[1:]))
    for base in bases:
        for candidate in (base.with_suffix(".py"), base / "__init__.py"):
            if candidate.is_file():
                return candidate
    return None


@functools.cache
def _direct_imports(path: Path, root: Path, mtime_ns: int, size: int) -> frozenset[Path]:
    """The project modules that the file at ``path`` imports by absolute name (memoised per file version).

    ``from package import module`` counts the module, and the package's ``__init__`` only when a name is
    taken from it, so that the stamp does not cover every module a package's ``__init__`` pulls in.
    """
    files: set[Path | None] = set()
    for node in ast.walk(ast.parse(path.read_bytes(), filename=str(path))):
        if isinstance(node, ast.Import):
            files.update(_module_file(alias.name, root) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                submodule = _module_file(f"{node.module}.{alias.name}", root)
                files.add(submodule if submodule is not None else _module_file(node.module, root))
    return frozenset(file for file in files if file is not None)


@functools.cache
def _digest(path: Path, mtime_ns: int, size: int) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def dependencies(path: Path, root: Path = ROOT) -> list[Path]:
    """``path`` and every project module it imports, directly or through other project modules, sorted."""
    seen: set[Path] = set()
    pending = [path.resolve()]
    while pending:
        file = pending.pop()
        if file in seen:
            continue
        seen.add(file)
        st = file.stat()
        pending.extend(_direct_imports(file, root, st.st_mtime_ns, st.st_size) - seen)
    return sorted(seen)


def stamp(path: Path, root: Path = ROOT) -> tuple[tuple[str, str], ...]:
    """The cache stamp of a kernel defined in ``path``: each dependency's path and content hash."""
    stamped = []
    for file in dependencies(path, root):
        st = file.stat()
        stamped.append((file.relative_to(root).as_posix(), _digest(file, st.st_mtime_ns, st.st_size)))
    return tuple(stamped)


def in_project(py_file: str) -> bool:
    """Whether a kernel's defining file lies in one of the project's packages."""
    path = Path(py_file).resolve()
    return any(path.is_relative_to(ROOT / folder) for folder in FOLDERS)


class _ProjectStamp:
    """Mixed into numba's locators: the stamp covers the kernel's project imports, not only its file."""

    _py_file: str

    def get_source_stamp(self) -> Any:
        return stamp(Path(self._py_file))

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        if not in_project(py_file):
            return None
        return super().from_function(py_func, py_file)  # type: ignore[misc]


class UserDirLocator(_ProjectStamp, caching.UserProvidedCacheLocator):
    """numba's locator for a ``NUMBA_CACHE_DIR`` folder, with the project stamp."""


class InTreeLocator(_ProjectStamp, caching.InTreeCacheLocator):
    """numba's locator for the package's ``__pycache__`` folders, with the project stamp."""


class UserWideLocator(_ProjectStamp, caching.UserWideCacheLocator):
    """numba's locator for the user's cache folder (where ``__pycache__`` is not writable, as in a
    read-only install), with the project stamp."""


LOCATORS = (UserDirLocator, InTreeLocator, UserWideLocator)
"""In numba's order of preference; numba's own locators follow for files outside the project."""
if caching.CacheImpl._locator_classes[: len(LOCATORS)] != list(LOCATORS):
    caching.CacheImpl._locator_classes[:0] = LOCATORS
