"""Safe file output: atomic writes (a hidden temporary file beside the target, renamed onto it), and
the one folder a process may write under.

A command confines its process to its output root (``confine``); every write, folder and deletion is
then checked to resolve inside it, symbolic links included (``check_inside``), so no name from a
recipe, a metadata file or a link planted in the output tree can make blendgen write elsewhere.
"""

from __future__ import annotations

import glob
import os
import re
import secrets
import shutil
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from blendgen.errors import UserError

# ours (below), and Blender's own while it saves a .blend file
_TEMPORARY = re.compile(r"\..*\.tmp-[0-9a-f]{8}(\..*)?|.*\.blend@")
_ROOT: list[str] = []  # the folder this process may write under (none: unconfined)
_COLLECTED = threading.local()  # .paths: where this thread's block of collect_written gathers paths


class OutsideRoot(UserError):
    """A path that resolves outside the output root."""


class WriteFailed(UserError):
    """A file that could not be written whole (a full disk, a quota, a read-only file system)."""


@contextmanager
def confine(root: str | os.PathLike) -> Iterator[None]:
    """Let this process write only under ``root`` (resolved now) while the block runs."""
    _ROOT.append(os.path.realpath(root))
    try:
        yield
    finally:
        _ROOT.pop()


def check_inside(path: str | os.PathLike) -> None:
    """Raise OutsideRoot unless ``path`` (resolving every symbolic link on the way) lies under the root."""
    if not _ROOT:
        return
    real, root = os.path.realpath(path), _ROOT[-1]
    if real != root and not real.startswith(root.rstrip(os.sep) + os.sep):
        shown = f"{path} (that is {real})" if real != os.path.abspath(path) else str(path)
        raise OutsideRoot(f"{shown}: outside the output root {root}: refusing to write there")


def file_in_the_way(folder: str | os.PathLike) -> Path | None:
    """The file (not a folder) at ``folder`` or at one of its parents, which would stop it being made."""
    folder = Path(folder)
    return next((p for p in [folder, *folder.parents] if p.exists() and not p.is_dir()), None)


def make_folder(path: str | os.PathLike) -> Path:
    """``mkdir -p`` of a folder under the root."""
    check_inside(path)
    Path(path).mkdir(parents=True, exist_ok=True)
    return Path(path)


def _temporary_name(path: Path) -> Path:
    """A hidden name beside ``path`` with its suffix, that remove_temporaries recognises."""
    return path.with_name(f".{path.stem}.tmp-{secrets.token_hex(4)}{path.suffix}")


@contextmanager
def atomic_write(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path`` (same suffix); on success it replaces ``path``.

    The temporary file is named like ``.frame_0001.tmp-1a2b3c4d.png`` so libraries that choose
    the format by extension still work. It is not created here: the caller writes it. On error
    it is removed and ``path`` is left as it was. Parent directories are created.
    """
    path = Path(path)
    check_inside(path)
    make_folder(path.parent)
    tmp = _temporary_name(path)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    in_place(path)


def in_place(path: Path) -> None:
    """Tell collect_written that ``path`` is in place, complete (atomic_write does, for every file it writes)."""
    paths = getattr(_COLLECTED, "paths", None)
    if paths is not None:
        paths.append(path)


@contextmanager
def collect_written(paths: list[Path]) -> Iterator[None]:
    """Append to ``paths`` every file that this thread puts in place (``in_place``) while the block runs."""
    _COLLECTED.paths = paths
    try:
        yield
    finally:
        _COLLECTED.paths = None


@contextmanager
def temporary(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary file's path next to ``path`` (named like atomic_write's), deleted after the block."""
    tmp = _temporary_name(Path(path))
    check_inside(tmp)
    try:
        yield tmp
    finally:
        tmp.unlink(missing_ok=True)


def remove(path: str | os.PathLike) -> None:
    """Delete a file, a folder with everything in it, or a symbolic link (not what it points to)."""
    check_inside(Path(path).parent)  # the link or folder itself lies under the root
    if os.path.islink(path) or not os.path.isdir(path):
        os.unlink(path)
    else:
        shutil.rmtree(path)  # unlinks the links inside, never follows them


def is_temporary(name: str) -> bool:
    """Whether a file name is that of a temporary file being written (or left by a killed writer)."""
    return _TEMPORARY.fullmatch(name) is not None


def remove_temporaries_of(path: str | os.PathLike) -> None:
    """Delete the temporary files that writers of ``path`` killed mid-write left beside it."""
    path = Path(path)
    check_inside(path.parent)
    for tmp in path.parent.glob(f".{glob.escape(path.stem)}.tmp-*{glob.escape(path.suffix)}"):
        if is_temporary(tmp.name):
            tmp.unlink()


def remove_temporaries(folder: str | os.PathLike) -> None:
    """Delete the temporary files that writers killed mid-write (SIGKILL, a crash) left below ``folder``."""
    check_inside(folder)
    for dirpath, _, names in os.walk(folder):
        for name in names:
            if is_temporary(name):
                os.unlink(os.path.join(dirpath, name))
