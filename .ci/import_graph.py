"""The import graph of ``swarm_env``, ``swarm_env.agents`` and ``swarm_env.train`` by layer, with loops.

Every import counts, wherever it stands (module level, inside a function, or
under ``TYPE_CHECKING``), since each is a dependency a reader must follow.
A module's layer is the first of ``LAYERS`` whose prefixes match its name.
The graph is sound when no module can reach itself through imports and no
module imports one of a higher layer. Prints the layers, bottom first, with
each module's imports, then each loop and upward import; exits 1 when there
is one. ``tests/test_architecture.py`` holds the same.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("swarm_env", "agents", "train")
"""The source folders: ``agents/`` and ``train/`` hold the ``swarm_env.agents`` and ``swarm_env.train``
subpackages."""
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundation", ("swarm_env.errors", "swarm_env.settings", "swarm_env.compiled", "swarm_env.kernel_cache",
                    "swarm_env.plugins")),
    ("models", ("swarm_env.config", "swarm_env.physics", "swarm_env.robot", "swarm_env.radio",
                "swarm_env.neighbours", "swarm_env.odometry", "swarm_env.faults", "swarm_env.policy",
                "swarm_env.observation", "swarm_env.rewards", "swarm_env.views")),
    ("slots", ("swarm_env.detection", "swarm_env.recovery", "swarm_env.tasks")),
    ("simulator", ("swarm_env.simulator",)),
    ("controllers", ("swarm_env.agents",)),
    ("api", ("swarm_env.env", "swarm_env.gym_envs", "swarm_env.registry", "swarm_env.render", "swarm_env.demo",
             "swarm_env")),
    ("tools", ("swarm_env.train",)),
)
"""The layers, bottom first: a module may import its own layer's modules and lower ones."""


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    if parts[0] != "swarm_env":
        parts = ("swarm_env", *parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every module of the packages, by dotted name."""
    return {module_name(p): p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))}


def imported(name: str, path: Path, known: dict[str, Path]) -> Iterator[str]:
    """The project modules ``name`` imports (``from pkg import mod`` counts as ``pkg.mod`` where that is one)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                yield target


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: set(imported(name, path, known)) for name, path in known.items()}


def layer(name: str) -> int:
    """The index in ``LAYERS`` of the layer ``name`` belongs to (the longest matching prefix wins)."""
    best, length = -1, -1
    for index, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if (name == prefix or name.startswith(prefix + ".")) and len(prefix) > length:
                best, length = index, len(prefix)
    if best < 0:
        raise SystemExit(f"module {name} is in no layer: add it to LAYERS in {Path(__file__).name}")
    return best


def loops(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for nxt in sorted(edges[node]):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(edges):
        if node not in index:
            visit(node)
    return found


def upward(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Each (importer, imported) pair whose imported module sits in a higher layer."""
    return [(a, b) for a in sorted(edges) for b in sorted(edges[a]) if layer(b) > layer(a)]


def main() -> int:
    edges = graph()
    for index, (title, _) in enumerate(LAYERS):
        members = sorted(name for name in edges if layer(name) == index)
        print(f"{index} {title}")
        for name in members:
            print(f"    {name} -> {', '.join(sorted(edges[name])) or '-'}")
    cycles, up = loops(edges), upward(edges)
    for cycle in cycles:
        print(f"LOOP: {' <-> '.join(cycle)}")
    for a, b in up:
        print(f"UPWARD: {a} ({LAYERS[layer(a)][0]}) imports {b} ({LAYERS[layer(b)][0]})")
    print(f"{len(edges)} modules, {sum(map(len, edges.values()))} imports, {len(cycles)} loops, {len(up)} upward")
    return 1 if cycles or up else 0


if __name__ == "__main__":
    sys.exit(main())
