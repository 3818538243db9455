"""Carries the Rust doc comments of psdm._psdm into its stubs (python/psdm/_psdm.pyi).

The native module's classes, functions, methods and properties carry their Rust
``///`` comments as ``__doc__``; IDEs and ``help()`` read the stubs instead. This
writes each docstring into the stub's matching definition (``--write``), or fails
listing the definitions whose docstring differs (``--check``, run by the tests).
Signatures stay as written by hand; only docstrings are generated.

    python scripts/stub_docs.py --write
    python scripts/stub_docs.py --check
"""

from __future__ import annotations

import argparse
import ast
import inspect
import subprocess
import sys
from pathlib import Path
from typing import Any

import psdm._psdm as native

STUB = Path(__file__).resolve().parent.parent / "python" / "psdm" / "_psdm.pyi"


def _doc(obj: Any) -> str | None:
    """The object's own docstring (not one inherited from a builtin)."""
    if isinstance(obj, staticmethod | classmethod):
        obj = obj.__func__
    doc = getattr(obj, "__doc__", None)
    if not isinstance(doc, str) or not doc.strip():
        return None
    name = getattr(obj, "__name__", None)
    if name and any(getattr(getattr(b, name, None), "__doc__", None) == doc for b in (object, type, Exception)):
        return None
    if isinstance(obj, type):
        for base in obj.__mro__[1:]:
            if base.__module__ == "builtins" and base.__doc__ == doc:
                return None
    return inspect.cleandoc(doc)


def _block(doc: str, indent: str) -> list[str]:
    text = doc.replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    lines = text.splitlines()
    if len(lines) == 1:
        return [f'{indent}"""{lines[0]}"""']
    body = [f"{indent}{ln}" if ln else "" for ln in lines[1:]]
    return [f'{indent}"""{lines[0]}', *body, f'{indent}"""']


def _targets(tree: ast.Module) -> list[tuple[ast.ClassDef | ast.FunctionDef, Any]]:
    """Every stub definition with a runtime object to take the docstring from. A
    stub-only base class (``_Memory``) takes its methods' docstrings from the first
    native class that the stub derives from it."""
    out: list[tuple[ast.ClassDef | ast.FunctionDef, Any]] = []
    classes = [n for n in tree.body if isinstance(n, ast.ClassDef)]
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and hasattr(native, node.name):
            out.append((node, getattr(native, node.name)))
        if not isinstance(node, ast.ClassDef):
            continue
        if hasattr(native, node.name):
            cls = getattr(native, node.name)
            out.append((node, cls))
        else:
            heirs = [c.name for c in classes if any(isinstance(b, ast.Name) and b.id == node.name for b in c.bases)]
            native_heirs = [h for h in heirs if hasattr(native, h)]
            if not native_heirs:
                continue
            cls = getattr(native, native_heirs[0])
        for sub in node.body:
            if isinstance(sub, ast.FunctionDef) and sub.name in vars(cls):
                out.append((sub, vars(cls)[sub.name]))
    return out


def _is_doc(stmt: ast.stmt) -> bool:
    return isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant) and isinstance(stmt.value.value, str)


def _is_ellipsis(stmt: ast.stmt) -> bool:
    return isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant) and stmt.value.value is Ellipsis


def render(source: str) -> str:
    """The stub with every docstring as the native module has it."""
    lines = source.splitlines()
    edits: list[tuple[int, int, list[str]]] = []  # replace lines[start:end] with new
    for node, obj in _targets(ast.parse(source)):
        doc = _doc(obj)
        first = node.body[0]
        indent = " " * (node.col_offset + 4)
        decorators = getattr(first, "decorator_list", [])
        row = (decorators[0].lineno if decorators else first.lineno) - 1
        if _is_doc(first):
            new = _block(doc, indent) if doc else ([] if node.body[1:] else [f"{indent}..."])
            edits.append((row, first.end_lineno or first.lineno, new))
        elif doc is None:
            continue
        elif _is_ellipsis(first) and len(node.body) == 1 and lines[row].strip() != "...":
            # `def f(...) -> X: ...` on one line: the docstring replaces the `...`.
            head = lines[row].rstrip()
            edits.append((row, row + 1, [head[: -len("...")].rstrip(), *_block(doc, indent)]))
        elif _is_ellipsis(first) and len(node.body) == 1:
            edits.append((row, row + 1, _block(doc, indent)))
        else:
            edits.append((row, row, _block(doc, indent)))
    for start, end, new in sorted(edits, key=lambda e: e[0], reverse=True):
        lines[start:end] = new
    return "\n".join(lines) + "\n"


def formatted(text: str) -> str:
    """`text` as `ruff format` leaves it (the lint step formats the stub too)."""
    ruff = Path(sys.executable).with_name("ruff")
    cmd = [str(ruff) if ruff.exists() else "ruff", "format", "--stdin-filename", str(STUB), "-"]
    return subprocess.run(cmd, input=text, capture_output=True, text=True, check=True).stdout


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="rewrite the stub's docstrings")
    mode.add_argument("--check", action="store_true", help="fail if a stub docstring differs")
    args = ap.parse_args()
    source = STUB.read_text()
    want = formatted(render(source))
    if args.write:
        if want != source:
            STUB.write_text(want)
        return 0
    if want != source:
        print(f"{STUB}: docstrings differ from the native module's; run python scripts/stub_docs.py --write")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
