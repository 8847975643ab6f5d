"""The import rules of the package's layers (docs/development.md, "Layout and rules").

* ``physics`` imports nothing of the package but ``params``, ``units``, ``errors``, ``_jit``;
* ``io`` imports nothing above it (no ``analysis``, ``batch``, ``sweep``, ``reproduce``,
  ``plotting``, ``cli``, ``app``);
* only ``plotting`` imports matplotlib;
* the bottom modules (``errors``, ``fileio``, ``_jit``) import nothing of the package;
* numba is imported by ``tapgrowth._jit`` alone (the others take it from there).

Each rule is checked twice: statically, on every ``import`` statement of the source (also
those inside functions, which run later), and dynamically, by importing each module in a fresh
interpreter and listing what got loaded.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).parents[1] / "src" / "tapgrowth"

#: package (first component under tapgrowth) -> top-level packages it must never import
FORBIDDEN: dict[str, tuple[str, ...]] = {
    "io": ("analysis", "batch", "sweep", "reproduce", "plotting", "cli", "app"),
    "fileio": ("*",),
    "errors": ("*",),
    "_jit": ("*",),
}
#: packages that may import only these packages of tapgrowth (besides themselves)
ONLY: dict[str, tuple[str, ...]] = {
    "physics": ("params", "units", "errors", "_jit"),
}
MATPLOTLIB_HOME = "plotting"


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def _is_type_checking(test: ast.expr) -> bool:
    """``if TYPE_CHECKING:`` / ``if typing.TYPE_CHECKING:`` (annotations only, never run)."""
    if isinstance(test, ast.Name):
        return test.id == "TYPE_CHECKING"
    return isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"


def _imports(path: Path, module: str | None = None) -> list[tuple[int, str]]:
    """Every module an import statement of ``path`` (the module ``module``) names, absolute
    (relative imports resolved), with its line."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    me = (module or _module_name(path)).split(".")
    package = me if path.name == "__init__.py" else me[:-1]
    typing_only = {
        id(n)
        for block in ast.walk(tree)
        if isinstance(block, ast.If) and _is_type_checking(block.test)
        for stmt in block.body
        for n in ast.walk(stmt)
    }
    out: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join([*base, node.module] if node.module else base)
            else:
                mod = node.module or ""
            out.append((node.lineno, mod))
            out.extend((node.lineno, f"{mod}.{a.name}") for a in node.names)
    return out


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _violations(module: str, imported: str) -> str | None:
    """Why ``module`` may not import ``imported`` (None: allowed)."""
    layer = _layer(module)
    if imported.split(".")[0] == "matplotlib" and layer != MATPLOTLIB_HOME:
        return "only tapgrowth.plotting imports matplotlib"
    if not imported.startswith("tapgrowth.") or _layer(imported) == layer:
        return None
    target = _layer(imported)
    if target in FORBIDDEN.get(layer, ()) or "*" in FORBIDDEN.get(layer, ()):
        return f"tapgrowth.{layer} must not import tapgrowth.{target}"
    if layer in ONLY and target not in ONLY[layer]:
        return f"tapgrowth.{layer} imports only {', '.join(ONLY[layer])}"
    return None


def test_every_rule_names_an_existing_package() -> None:
    names = {p.stem if p.is_file() else p.name for p in SRC.iterdir()}
    for layer in [*FORBIDDEN, *ONLY, MATPLOTLIB_HOME]:
        assert layer in names, layer


def test_import_statements_follow_the_layer_rules() -> None:
    bad = []
    for path in _modules():
        module = _module_name(path)
        for line, imported in _imports(path):
            why = _violations(module, imported)
            if why:
                bad.append(f"{path.relative_to(SRC.parent)}:{line}: imports {imported}: {why}")
    assert not bad, "\n".join(bad)


def test_the_static_check_sees_lazy_and_relative_imports(tmp_path: Path) -> None:
    """The checker itself can fail: imports inside a function, relative imports."""
    probe = tmp_path / "probe.py"
    probe.write_text(
        "import numpy\n"
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n"
        "    from tapgrowth.cli import main\n"
        "def f():\n"
        "    import matplotlib.pyplot\n"
        "    from ..analysis import fitting\n"
        "    from . import curves\n"
    )
    found = [m for _, m in _imports(probe, "tapgrowth.io.probe")]
    assert "tapgrowth.analysis.fitting" in found and "tapgrowth.io.curves" in found
    assert "tapgrowth.cli" not in found  # under TYPE_CHECKING: never imported at run time
    why = [_violations("tapgrowth.io.probe", m) for m in found]
    assert sum(w is not None for w in why) == 3  # matplotlib, analysis, analysis.fitting
    assert _violations("tapgrowth.physics.forces", "tapgrowth.growth")
    assert _violations("tapgrowth.physics.forces", "tapgrowth.units") is None
    assert _violations("tapgrowth.plotting.curves", "matplotlib") is None
    assert _violations("tapgrowth.fileio", "tapgrowth.errors")


_PROBE = """
import importlib, json, sys
loaded = {}
for name in sys.argv[1:]:
    importlib.import_module(name)
    loaded[name] = sorted(set(sys.modules))
print(json.dumps(loaded))
"""


def _loaded_after_import(names: list[str]) -> dict[str, list[str]]:
    """Modules in ``sys.modules`` after importing each of ``names`` in one fresh interpreter
    per name (so that nothing imported by another module counts), less those that the
    package itself (``import tapgrowth``: the public API) loads."""
    env = {**os.environ, "PYTHONPATH": str(SRC.parent)}
    env.pop("MPLBACKEND", None)
    out: dict[str, list[str]] = {}
    for name in names:
        r = subprocess.run(
            [sys.executable, "-c", _PROBE, name],
            capture_output=True,
            text=True,
            env=env,
            check=False,
        )
        assert r.returncode == 0, r.stderr
        out.update(json.loads(r.stdout))
    base = set(out.pop("tapgrowth", []))
    return {k: sorted(set(v) - base) for k, v in out.items()}


def _package_modules(layer: str) -> list[str]:
    return [_module_name(p) for p in _modules() if _layer(_module_name(p)) == layer]


@pytest.mark.parametrize("layer", ["io", "physics", "fileio", "errors"])
def test_importing_a_layer_loads_nothing_above_it(layer: str) -> None:
    loaded = _loaded_after_import(["tapgrowth", *_package_modules(layer)])
    assert loaded
    bad = []
    for name, modules in loaded.items():
        for m in modules:
            why = _violations(name, m)
            if why:
                bad.append(f"import {name} loads {m}: {why}")
    assert not bad, "\n".join(bad)


def test_nothing_but_plotting_loads_matplotlib_on_import() -> None:
    names = [
        _module_name(p)
        for p in _modules()
        if _layer(_module_name(p)) not in (MATPLOTLIB_HOME, "app")
        and _module_name(p) != "tapgrowth.__main__"
    ]
    # one interpreter for all: importing everything (the CLI too) must not load matplotlib
    env = {**os.environ, "PYTHONPATH": str(SRC.parent)}
    code = (
        "import importlib, sys\n"
        f"for n in {names!r}:\n"
        "    importlib.import_module(n)\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib'))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]", r.stdout


def test_no_module_below_the_cli_prints() -> None:
    """Printing and click belong to ``tapgrowth.cli`` (and ``__main__``); the rest returns."""
    bad = []
    for path in _modules():
        module = _module_name(path)
        if _layer(module) in ("cli", "__main__"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "print"
            ):
                bad.append(f"{module}:{node.lineno}: print()")
        bad += [
            f"{module}:{line}: imports {m}"
            for line, m in _imports(path)
            if m.split(".")[0] == "click"
        ]
    assert not bad, "\n".join(bad)


def test_plotting_functions_follow_one_convention() -> None:
    """``plot_<thing>(result, ..., ax=None, **kwargs) -> Axes`` everywhere in plotting; multi-panel
    figures are ``figure_<thing>``; no two plotting modules define the same ``plot_`` name."""
    import importlib
    import inspect

    seen: dict[str, str] = {}
    bad = []
    for path in sorted((SRC / "plotting").glob("*.py")):
        mod = importlib.import_module(_module_name(path))
        for name in getattr(mod, "__all__", []):
            fn = getattr(mod, name)
            if not name.startswith("plot_"):
                continue
            if fn.__module__ != mod.__name__:
                continue  # an alias or re-export
            if name in seen:
                bad.append(f"{name} in {seen[name]} and {mod.__name__}")
            seen[name] = mod.__name__
            sig = inspect.signature(fn)
            params = list(sig.parameters.values())
            ax = sig.parameters.get("ax")
            if ax is None or ax.default is not None:
                bad.append(f"{mod.__name__}.{name}: no ax=None parameter")
            if params[0].kind not in (params[0].POSITIONAL_ONLY, params[0].POSITIONAL_OR_KEYWORD):
                bad.append(f"{mod.__name__}.{name}: the result is not its first argument")
            if str(sig.return_annotation) not in ("Axes", "'Axes'"):
                bad.append(f"{mod.__name__}.{name}: returns {sig.return_annotation}, not Axes")
    assert len(seen) >= 10 and not bad, "\n".join(bad)


#: the most arguments a compiled function takes: parameters travel in small named bundles
#: (tuples, packed arrays), not long positional lists ("about 12"; the kv likelihood's
#: compiled χ² takes 13: data, model and noise arrays besides its packed source)
MAX_COMPILED_ARGS = 13


def _compiled_functions(tree: ast.AST) -> list[ast.FunctionDef]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef):
            for dec in node.decorator_list:
                text = ast.unparse(dec)
                if "njit" in text or "numba.jit" in text or text.startswith("jit"):
                    out.append(node)
                    break
    return out


def test_no_compiled_function_takes_a_long_argument_list() -> None:
    """Every ``numba.njit`` function of the package has at most ``MAX_COMPILED_ARGS``
    arguments (the generalized-Maxwell kernel and the spectrum's step tables took 15 before
    their bundles)."""
    found, long = 0, []
    for path in sorted(SRC.rglob("*.py")):
        for fn in _compiled_functions(ast.parse(path.read_text(encoding="utf-8"))):
            found += 1
            n = len(fn.args.posonlyargs) + len(fn.args.args) + len(fn.args.kwonlyargs)
            if n > MAX_COMPILED_ARGS:
                long.append(f"{path.relative_to(SRC)}:{fn.lineno} {fn.name} ({n})")
    assert found > 50, f"only {found} compiled functions found: the decorator check is off"
    assert not long, "compiled functions with long argument lists: " + ", ".join(long)


def test_numba_is_imported_through_jit_alone() -> None:
    """``tapgrowth._jit`` makes numba's first-call set-up lighter before anything compiles
    (its docstring); a module importing numba itself could compile first, so none does."""
    users, bad = 0, []
    for path in _modules():
        module = _module_name(path)
        for line, imported in _imports(path):
            if imported == "tapgrowth._jit.numba":
                users += 1
            if imported.split(".")[0] == "numba" and module != "tapgrowth._jit":
                bad.append(f"{path.relative_to(SRC.parent)}:{line}: imports {imported}")
    assert users >= 10, f"only {users} modules take numba from tapgrowth._jit"
    assert not bad, "import numba through tapgrowth._jit: " + ", ".join(bad)
