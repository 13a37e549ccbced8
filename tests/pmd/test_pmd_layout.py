"""The PMD feature lives in graspsim/pmd, after mapping in the flow: hands, glove and mapping
never import it, and hands imports neither glove nor mapping."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "graspsim"


def _imported_packages(package: str) -> dict[str, set[str]]:
    """For each module file of ``graspsim.<package>``: the graspsim subpackages it imports."""
    out: dict[str, set[str]] = {}
    for path in (ROOT / package).rglob("*.py"):
        found: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                names = [node.module]
            found |= {n.split(".")[1] for n in names
                      if n.startswith("graspsim.") and n.count(".") >= 1}
        out[path.name] = found - {package}
    return out


@pytest.mark.parametrize("package,forbidden", [
    ("hands", {"pmd", "glove", "mapping"}),
    ("glove", {"pmd"}),
    ("mapping", {"pmd"}),
])
def test_upstream_packages_do_not_import_the_pmd_feature(package, forbidden):
    imports = _imported_packages(package)
    assert imports, f"no modules found in graspsim/{package}"
    bad = {(module, dep) for module, deps in imports.items() for dep in deps & forbidden}
    assert bad == set()


def test_the_pmd_package_holds_the_feature():
    names = {p.stem for p in (ROOT / "pmd").glob("*.py")}
    assert {"basis", "fit", "analysis", "report", "teleop", "posture_space",
            "protocol", "synthetic", "record"} <= names
    assert not list((ROOT / "hands").glob("pmd*.py"))
    assert not list((ROOT / "glove").glob("pmd*.py"))
