"""The documented defaults are the defaults in force."""

from __future__ import annotations

import json
import re
from pathlib import Path

import psdm

DOCS = Path(__file__).resolve().parents[1] / "docs"
MINIMAL = 'name = "m"\n[arena]\nsize = [1.0, 1.0]\n[light]\nposition = [0.5, 0.5]\n'


def _documented(section: str) -> dict[str, object]:
    text = (DOCS / "arena-format.md").read_text()
    body = text.split(f"### `[{section}]`", 1)[1].split("###", 1)[0]
    rows = re.findall(r"^\| `(\w+)` \| ([^|]+) \|", body, flags=re.M)
    return {k: json.loads(v.strip()) for k, v in rows}


def test_arena_format_lists_every_parameter_with_its_default():
    config = psdm.Arena.from_toml(MINIMAL).config
    for section, values in config.items():
        documented = _documented(section)
        assert set(documented) == set(values), section
        for key, value in values.items():
            assert documented[key] == value, f"[{section}] {key}: docs {documented[key]} != {value}"


def test_every_public_class_and_member_is_documented():
    """The documentation lives on the Python classes (the native handles behind
    them carry none): help() finds a docstring on every public class, function,
    method and property of the package."""
    import inspect

    missing = []
    for name in psdm.__all__:
        obj = getattr(psdm, name)
        if not (inspect.isclass(obj) or inspect.isfunction(obj)):
            continue
        if not inspect.getdoc(obj):
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for member, value in vars(obj).items():
                if member.startswith("_") or not (callable(value) or isinstance(value, property | staticmethod)):
                    continue
                if not inspect.getdoc(getattr(obj, member)):
                    missing.append(f"{name}.{member}")
    assert missing == []
    assert "Reads the word (data_bits,) at an address" in (psdm.KanervaSDM.read.__doc__ or "")


def test_the_architecture_map_names_every_module():
    """docs/architecture.md is the map: every source file of the crates and the
    packages is named in it, with its folder (lib.rs, mod.rs and __init__.py aside)."""
    root = DOCS.parent
    text = (DOCS / "architecture.md").read_text()
    folders = ["crates/psdm-core/src", "crates/psdm-sim/src", "crates/psdm-py/src"]
    folders += ["python/psdm", "python/psdm_cli"]
    skip = ("lib.rs", "mod.rs", "__init__.py", "__main__.py")
    missing = []
    for folder in folders:
        for f in sorted((root / folder).rglob("*")):
            if f.suffix not in (".rs", ".py") or f.name in skip:
                continue
            # Named as folder/file where it lives in a subfolder, else by its name.
            sub = f.parent.relative_to(root / folder)
            name = f.name if sub == Path(".") else f"{sub.as_posix()}/{f.name}"
            if not re.search(r"(?<![\w.])" + re.escape(name) + r"\b", text):
                missing.append(f"{folder}/{name}")
    assert missing == [], f"docs/architecture.md does not name {missing}"


def test_results_is_the_current_results_only():
    """docs/results.md holds the current tables (history lives in docs/history/)."""
    lines = (DOCS / "results.md").read_text().splitlines()
    assert len(lines) <= 400, f"docs/results.md has {len(lines)} lines"


def test_section_references_name_sections_that_exist():
    """`docs/X.md, "Section"` anywhere in the repository names a heading of X."""
    root = DOCS.parent
    sources = [root / "README.md", root / "CONTRIBUTING.md", *DOCS.rglob("*.md")]
    for folder in ("python", "scripts", "benches", "crates", "tests"):
        sources += [p for p in (root / folder).rglob("*") if p.suffix in (".py", ".rs", ".md", ".toml")]
    sources = [p for p in sources if "history" not in p.parts and p.name != "test_docs.py"]
    ref = re.compile(r'(docs/[\w/.-]+\.md),\s+"([^"]+)"')
    # A section is a heading, a paragraph's bold label or a table's field name.
    label = re.compile(r"^(?:#+ |\*\*|\| `)(.*)$", flags=re.M)
    broken = []
    for path in sources:
        text = " ".join(re.sub(r"^\s*(//[/!]|#)", " ", path.read_text(), flags=re.M).split())
        for doc, section in ref.findall(text):
            target = root / doc
            labels = label.findall(target.read_text()) if target.exists() else []
            if not any(h.startswith(section) for h in labels):
                broken.append(f'{path.relative_to(root)}: {doc}, "{section}"')
    assert broken == [], "\n".join(broken)
