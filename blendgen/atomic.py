"""Atomic file output: write to a hidden temporary file beside the target, then rename onto it."""

from __future__ import annotations

import os
import re
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

# ours (below), and Blender's own while it saves a .blend file
_TEMPORARY = re.compile(r"\..*\.tmp-[0-9a-f]{8}(\..*)?|.*\.blend@")


@contextmanager
def atomic_write(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path`` (same suffix); on success it replaces ``path``.

    The temporary file is named like ``.frame_0001.tmp-1a2b3c4d.png`` so libraries that choose
    the format by extension still work. It is not created here: the caller writes it. On error
    it is removed and ``path`` is left as it was. Parent directories are created.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp-{secrets.token_hex(4)}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def remove_temporaries(folder: str | os.PathLike) -> None:
    """Delete the temporary files that writers killed mid-write (SIGKILL, a crash) left below ``folder``."""
    for dirpath, _, names in os.walk(folder):
        for name in names:
            if _TEMPORARY.fullmatch(name):
                os.unlink(os.path.join(dirpath, name))
