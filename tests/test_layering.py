"""The package's layering: imports only point down (cli -> runner -> stages -> domain -> artifacts/geometry/errors).

Domain packages know nothing of run directories' stages or the CLI; pipeline packages never import the
simulator at module level (only explicitly chosen backends may, inside the function that needs it).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "omnimanip_cli"
DOMAIN = ("perception", "reasoning", "geometry", "planning", "render", "robot", "rrc", "artifacts", "environment",
          "viz")
HIGH = ("omnimanip_cli.stages", "omnimanip_cli.cli", "omnimanip_cli.runner")


def _imports(path: Path, module_level_only: bool) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text())
    found: list[tuple[int, str]] = []

    def visit(node: ast.AST, top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue  # type-only imports create no runtime dependency
            inner = top and not isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.ImportFrom) and child.module and (top or not module_level_only):
                found.append((child.lineno, child.module))
            elif isinstance(child, ast.Import) and (top or not module_level_only):
                found.extend((child.lineno, a.name) for a in child.names)
            visit(child, inner)

    visit(tree, True)
    return found


def _modules(package: str) -> list[Path]:
    return sorted((PACKAGE / package).rglob("*.py"))


@pytest.mark.parametrize("package", DOMAIN)
def test_domain_packages_never_import_stages_or_cli(package: str) -> None:
    bad = [f"{p.relative_to(PACKAGE)}:{line} imports {mod}" for p in _modules(package)
           for line, mod in _imports(p, module_level_only=False) if mod.startswith(HIGH)]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("package", (*DOMAIN, "stages"))
def test_pipeline_packages_never_import_the_simulator_at_module_level(package: str) -> None:
    bad = [f"{p.relative_to(PACKAGE)}:{line} imports {mod}" for p in _modules(package)
           for line, mod in _imports(p, module_level_only=True) if mod.startswith("omnimanip_cli.sim")]
    assert not bad, "\n".join(bad)


def test_sim_environment_and_task_base_form_no_import_cycle() -> None:
    base = [m for _, m in _imports(PACKAGE / "sim" / "tasks" / "base.py", module_level_only=True)]
    assert "omnimanip_cli.sim.environment" not in base
