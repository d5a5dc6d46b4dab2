"""Two test files that pytest would import under one module name (same basename, no package between
them) stop the whole run at collection: fail here, naming both, instead."""
from collections import defaultdict
from pathlib import Path

TESTS = Path(__file__).resolve().parent


def module_name(path: Path) -> str:
    """The name pytest's default (prepend) import mode gives a test file: its basename, prefixed by the
    packages (folders with __init__.py) it sits in."""
    parts = [path.stem]
    folder = path.parent
    while (folder / "__init__.py").is_file():
        parts.insert(0, folder.name)
        folder = folder.parent
    return ".".join(parts)


def test_every_test_module_has_its_own_name():
    seen = defaultdict(list)
    for path in TESTS.rglob("test_*.py"):
        seen[module_name(path)].append(str(path.relative_to(TESTS)))
    clashes = {name: paths for name, paths in seen.items() if len(paths) > 1}
    assert not clashes, f"test files that share a module name (rename one): {clashes}"
