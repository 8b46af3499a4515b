"""Which code made a result: the package version and a hash of the sources that shape it.

``source_hash(modules)`` hashes the named package files and every package file they import,
transitively (read from their import statements, function-level imports included), so a result
is tied to exactly the code that can change it: the workflow keys each rule on the modules of its
output, the run datasets and checkpoints on the solver's (``code_version()``).
"""
from __future__ import annotations

import ast
import hashlib
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
SOLVER_MODULES = ("simulate.py",)  # a run: the solver, its terms, cases, io, the free-surface flags


def _imported(path, root):
    """The package files that the module at ``path`` imports (relative imports and rhodsph.*),
    anywhere in it, function-level imports included. ``from . import __version__`` names the
    package __init__, whose own imports are not followed (it imports the solver for users)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name.split(".", 1)[1] for a in node.names if a.name.startswith("rhodsph.")]
            base = root
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # from .x import y, from . import x, from ..x import y
                base = path.parent
                for _ in range(node.level - 1):
                    base = base.parent
                modname = node.module or ""
            elif node.module == "rhodsph" or (node.module or "").startswith("rhodsph."):
                base, modname = root, node.module[len("rhodsph."):]
            else:
                continue
            # the module itself, and each imported name that is a submodule of it
            names = ([modname] if modname else []) + [f"{modname}.{a.name}" if modname else a.name for a in node.names]
        else:
            continue
        for name in names:
            stem = base.joinpath(*name.split("."))
            for f in (stem.with_suffix(".py"), stem / "__init__.py"):
                if f.is_file() and f != root / "__init__.py":
                    found.add(f)
    return found


def module_closure(modules, root=None):
    """``modules`` (file names under the package) and every package file they import, transitively."""
    root = Path(root) if root else PACKAGE_DIR
    todo = [root / m for m in modules]
    seen = set()
    while todo:
        f = todo.pop()
        if f not in seen:
            seen.add(f)
            todo.extend(_imported(f, root) - seen)
    return sorted(seen)


def source_hash(modules, root=None):
    """Hash of the package files in ``module_closure(modules)``, names and contents."""
    root = Path(root) if root else PACKAGE_DIR
    h = hashlib.sha256()
    for f in module_closure(modules, root):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def package_version():
    try:
        return version("rhodsph")
    except PackageNotFoundError:  # a source tree that was not installed
        return "0.1.0+src"


def code_version(modules=SOLVER_MODULES):
    """``<package version>+src.<hash of the modules' sources>``: the code of a run by default."""
    return f"{package_version()}+src.{source_hash(modules)}"
