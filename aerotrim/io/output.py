"""Safe output files: destinations checked before computing, no overwrite without ``force``,
atomic writes (a temporary file in the same folder, renamed into place when complete).

Every command follows the same rule: an existing file is never replaced unless ``--force`` is
given, and an interrupted or failed write leaves no partial file behind.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from ..errors import InputError

__all__ = ["check_destination", "check_directory", "atomic_path"]


def _writable_dir(d, field, value):
    if d.exists() and not d.is_dir():
        raise InputError(field, str(value), f"a path whose folder {str(d)!r} is a folder (it is a file)")
    if not d.is_dir():
        raise InputError(field, str(value), f"a path in an existing folder ({str(d)!r} does not exist)")
    if not os.access(d, os.W_OK | os.X_OK) or not _can_create(d):
        raise InputError(field, str(value), f"a path in a writable folder ({str(d)!r} is read-only)")


def _can_create(d):
    """Whether a file can really be created in folder ``d`` (read-only mounts, /proc, ...)."""
    try:
        with tempfile.TemporaryFile(dir=d):
            return True
    except OSError:
        return False


def check_destination(path, field, force=False, suffixes=None):
    """Check that ``path`` can be written, before any computation; return it as a Path.

    Parameters
    ----------
    path : str or Path
        The output file.
    field : str
        The option that gave it (``"--out"``), named in errors.
    force : bool
        Allow replacing an existing file.
    suffixes : tuple of str, optional
        Accepted file suffixes (``(".npz",)``).
    """
    p = Path(path).expanduser()
    if str(path).endswith(("/", os.sep)) or p.is_dir():
        raise InputError(field, str(path), "a file name (this is a folder)")
    if suffixes and p.suffix.lower() not in suffixes:
        raise InputError(field, str(path), f"a file name ending in {' or '.join(suffixes)}")
    _writable_dir(p.parent if str(p.parent) else Path("."), field, path)
    if p.exists() and not force:
        raise InputError(field, str(path), "a new file (it exists; add --force to overwrite it)")
    return p


def check_directory(path, field, files=(), force=False):
    """Check (and create) an output folder and the files that will be written into it.

    The folder may not exist yet (it is created, with its parents, if its nearest existing
    ancestor is a writable folder). ``files`` are the names written inside; an existing one
    needs ``force``.
    """
    d = Path(path).expanduser()
    if d.exists() and not d.is_dir():
        raise InputError(field, str(path), "a folder (it is an existing file)")
    ancestor = d
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(field, str(path), f"a folder ({str(ancestor)!r} is a file)")
    if not os.access(ancestor, os.W_OK | os.X_OK) or not _can_create(ancestor):
        raise InputError(field, str(path), f"a writable folder ({str(ancestor)!r} is read-only)")
    existing = [f for f in files if (d / f).exists()]
    if existing and not force:
        raise InputError(field, str(path), f"a folder without {', '.join(existing)} (they exist; "
                         "add --force to overwrite them)")
    d.mkdir(parents=True, exist_ok=True)
    return d


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path next to ``path`` (same suffix); on success rename it onto ``path``.

    On an exception (including ``KeyboardInterrupt``) the temporary file is removed and ``path``
    is left as it was. Writers that add a suffix (``numpy.savez``) see the right one already.
    """
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.stem}.", suffix=f".part{p.suffix}", dir=p.parent or ".")
    os.close(fd)
    os.unlink(tmp)  # the writer creates it
    try:
        try:
            yield tmp
        except OSError as exc:
            raise InputError(str(path), None, f"a writable destination ({exc.strerror or exc})") from None
        if not os.path.exists(tmp):
            raise InputError(str(path), None, "a file written by the command (nothing was written)")
        os.replace(tmp, p)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
