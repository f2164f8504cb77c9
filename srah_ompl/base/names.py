"""Names that become part of a file or folder name (scenario names, planner labels).

Examples
--------
>>> check_file_name("label", "srah-1.2"), file_name_part("a/b c")
('srah-1.2', 'a_b_c')
"""

from __future__ import annotations

import re
from typing import Any

__all__ = ["SAFE_NAME", "check_file_name", "file_name_part"]

#: Letters, digits and ``-_.+``, not starting with a dot, at most 100 characters. No ``/``,
#: ``..`` or absolute path can then take a result outside the folder it belongs in.
SAFE_NAME = re.compile(r"[A-Za-z0-9_+\-][A-Za-z0-9._+\-]{0,99}")


def check_file_name(key: str, v: Any) -> str:
    """``v`` if it is a safe file-name part (:data:`SAFE_NAME`), else ValueError naming ``key``."""
    if not isinstance(v, str) or not SAFE_NAME.fullmatch(v):
        raise ValueError(f"{key} must be 1 to 100 letters, digits or - _ . + (not starting "
                         f"with a dot; it names files), got {v!r}")
    return v


def file_name_part(text: str) -> str:
    """``text`` made safe for a file name: every other character becomes ``_``."""
    out = re.sub(r"[^A-Za-z0-9._+\-]", "_", str(text))[:100]
    return "_" + out[1:] if not out or out[0] == "." else out
