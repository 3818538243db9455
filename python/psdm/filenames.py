"""File names made from names a user wrote (arena names): only letters, digits,
'.', '_' and '-', never a path, never empty, of bounded length."""

from __future__ import annotations

import hashlib
import re

#: The longest stem made from a name, before any hash suffix.
MAX_STEM = 60

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def file_stem(name: str) -> str:
    """`name` as one file-name component. A name that is already safe and short is
    kept as it is; any other gets its safe part and 8 hex digits of the name's hash,
    so that different names never map to one stem ("a/b" and "a_b" differ)."""
    safe = _UNSAFE.sub("_", name).strip("._") or "unnamed"
    if safe == name and len(name) <= MAX_STEM:
        return name
    digest = hashlib.sha256(name.encode()).hexdigest()[:8]
    return f"{safe[:MAX_STEM]}-{digest}"
