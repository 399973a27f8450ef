"""Output paths: one rule for every file armplan writes.

:func:`prepare_output` is called for every output path **before** any planning or plotting starts
(the CLI) and again by each writer (the library), so that a path that cannot be written costs one
line and exit code 2 up front instead of a traceback after minutes of work. Parent folders are
created the same way everywhere (``mkdir -p``).
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InputError
from ._validate import short


def prepare_output(path: str | os.PathLike, field: str, directory: bool = False) -> Path:
    """Create the parent folders of ``path`` and check that it can be written.

    Parameters
    ----------
    path : the file (or, with ``directory``, the folder) to be written
    field : the option or argument that named it, for the message (``--plot``, ``-o``)
    directory : ``path`` is a folder to write files into

    Returns
    -------
    Path

    Raises
    ------
    InputError
        one line naming ``field`` when the path is empty, is a folder (or a file, for
        ``directory``), its folder cannot be created, or nothing can be written there.
    """
    s = os.fspath(path)
    if not str(s).strip():
        raise InputError(f"{field}: the path is empty")
    p = Path(s)
    folder = p if directory else p.parent
    try:
        if not directory and p.is_dir():
            raise InputError(f"{field}: {short(str(p))} is a folder, not a file")
        if directory and p.exists() and not p.is_dir():
            raise InputError(f"{field}: {short(str(p))} exists and is not a folder")
        bad = next((a for a in [folder, *folder.parents] if a.exists() and not a.is_dir()), None)
        if bad is not None:
            raise InputError(f"{field}: cannot write {short(str(p))}: {short(str(bad))} is a file, not a folder")
        folder.mkdir(parents=True, exist_ok=True)
        if directory:
            # a real write, not os.access: permission bits say nothing for root or read-only mounts
            with tempfile.TemporaryFile(dir=folder):
                pass
        else:
            existed = p.exists()
            with open(p, "ab"):  # append mode: an existing file is not truncated here
                pass
            if not existed:
                p.unlink()
    except InputError:
        raise
    except (OSError, ValueError) as e:
        why = getattr(e, "strerror", None) or str(e)
        raise InputError(f"{field}: cannot write {short(str(p))} ({why})") from None
    return p
