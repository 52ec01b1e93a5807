"""Writing a file all at once: a temporary file in the same folder, then a rename.

A reader never sees a half-written file, and a failed or interrupted write leaves
what was there. The data reaches the disk (fsync) before the rename, so a crash
cannot leave an empty file under the final name.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
import threading
from pathlib import Path

from .messages import quoted_path

TEMPORARY_SUFFIX = ".tmp"


def name_limit(folder) -> int:
    """The longest file name, in bytes, that ``folder``'s file system accepts."""
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def temporary_name(path: Path) -> str:
    """A hidden, unique name beside ``path`` that fits the file system's name limit."""
    tail = f".{secrets.token_hex(4)}{TEMPORARY_SUFFIX}"
    room = name_limit(path.parent) - len(tail) - 1
    # Names are bytes on POSIX (os.fsencode): a name that is not UTF-8 stays as it is.
    stem = os.fsdecode(os.fsencode(path.name)[: max(room, 1)])
    return f".{stem}{tail}"


def written_path(path) -> Path:
    """The file a write to ``path`` replaces: a symlink's target, so that the link stays
    and shows the new file (as ffmpeg and image tools write through one), else ``path``."""
    path = Path(path)
    return Path(os.path.realpath(path)) if path.is_symlink() else path


def check_output_path(path, suffix: str = ".png") -> Path:
    """Raise ValueError unless ``path`` can take a new ``suffix`` file, before any work.

    It must end in ``suffix``, not be a folder, sit in an existing folder that takes a
    new file (tried: one is created and removed), and have a name the file system
    accepts; through a symlink, the same holds for the file it points to, which must be
    a regular file (or not yet exist).
    """
    if not isinstance(path, (str, os.PathLike)) or str(path) == "":
        raise ValueError(f"the output file needs a name ending in {suffix}")
    text = os.fsdecode(path)  # as given, slash and all
    path = Path(path)
    shown = quoted_path(path)
    if text.endswith(os.sep):  # Path() drops the slash; the user named a folder
        raise ValueError(f"the output path ends in {os.sep!r}, a folder's: {quoted_path(text)}")
    if path.suffix.lower() != suffix:
        raise ValueError(f"the output file must end in {suffix}: {shown}")
    limit = name_limit(path.parent if path.parent.is_dir() else ".")
    if len(os.fsencode(path.name)) > limit:
        raise ValueError(f"the output file name is longer than {limit} bytes: {shown}")
    if path.is_dir():
        raise ValueError(f"the output path is a folder, not a file: {shown}")
    target = written_path(path)
    if target != path:
        if target.exists() and not target.is_file():
            raise ValueError(
                f"the output path is a link to {quoted_path(target)}, which is not a file: {shown}"
            )
        path = target
    folder = path.parent
    if not folder.is_dir():
        if folder.exists():
            raise ValueError(f"the output folder {quoted_path(folder)} is a file, not a folder")
        raise ValueError(f"the output folder does not exist: {quoted_path(folder)}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"the output folder is not writable: {quoted_path(folder)}")
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"the output file is not writable: {shown}")
    probe_folder(path)
    return Path(text)


def check_not_a_mount_point(folder: Path, what: str) -> None:
    """Raise ValueError when ``folder`` is a mount point: a folder output (``what``) is
    built beside it and moved into its place, and a mount point cannot be replaced (the
    rename said "Device or resource busy" once the work was done)."""
    if folder.is_dir() and os.path.ismount(folder):
        raise ValueError(
            f"the output folder {quoted_path(folder)} is a mount point, which {what} "
            f"cannot replace: name a new folder inside it ({quoted_path(folder / 'out')})"
        )


def probe_folder(path: Path) -> None:
    """Create and remove a temporary file beside ``path``, as the writes that follow
    will: a folder that permission bits call writable may still take no file (/proc,
    /sys or a read-only mount for root), and that is found out here, before the work.
    Raises ValueError naming the folder."""
    from .interrupts import signals_blocked

    probe = path.parent / temporary_name(path)
    # A Ctrl-C between the file's creation and its removal left it behind: the signals
    # wait for the few system calls.
    with signals_blocked():
        try:
            fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except OSError as exc:
            raise ValueError(
                f"the output folder {quoted_path(path.parent)} takes no new file "
                f"({exc.strerror or exc}): write the output elsewhere"
            ) from None
        try:
            os.close(fd)
        finally:
            with contextlib.suppress(OSError):
                os.unlink(probe)


_umask_lock = threading.Lock()


def _current_umask() -> int:
    """The process's umask. Reading it means setting it, so the two calls are made
    under a lock: frame sequences write files from several threads at once."""
    with _umask_lock:
        umask = os.umask(0o077)
        os.umask(umask)
    return umask


def write_atomically(path, write, through_links: bool = False) -> None:
    """Call ``write(binary_file)`` on a temporary file, then rename it to ``path``.

    A new file gets the usual permissions (0666 less the umask); a replaced regular
    file keeps its permission bits (not a device's or a FIFO's, which a symlink in its
    place could lend: /dev/null's 0666). ``through_links`` (the user's own outputs):
    a symlink to a regular file, or to a name not yet taken, has its target replaced
    and stays; otherwise, as always for the cache, a link is replaced itself, never
    followed. An OSError always names ``path``.
    """
    write_atomically_together([(path, write)], through_links)


def write_atomically_together(writes, through_links: bool = False) -> None:
    """write_atomically for several files that go together (an image and its record):
    every ``(path, write)`` is written to its temporary file first, and only once all
    of them are on the disk are they renamed into place, one after the other with the
    signals held, so a full disk or a failed write changes none of them and a Ctrl-C
    cannot fall between two renames."""
    from .interrupts import signals_blocked

    staged = []
    try:
        for path, write in writes:
            staged.append(_staged(path, write, through_links))
        with signals_blocked():
            while staged:
                temporary, final, named = staged[0]
                try:
                    os.replace(temporary, final)
                except OSError as exc:
                    raise OSError(exc.errno, exc.strerror or str(exc), named) from None
                staged.pop(0)
    finally:
        for temporary, _, _ in staged:
            with contextlib.suppress(OSError):
                os.unlink(temporary)


def _staged(path, write, through_links: bool) -> tuple:
    """``write`` done into a temporary file beside the file ``path`` names, on the disk
    and given its permission bits: (temporary, final path, the path as named)."""
    path = Path(path)
    named = str(path)  # errors name what the caller gave, not a link's target
    if through_links:
        target = written_path(path)
        if not target.exists() or target.is_file():
            path = target
    try:
        info = os.stat(path)
    except OSError:
        info = None
    if info is not None and stat.S_ISREG(info.st_mode):
        mode = stat.S_IMODE(info.st_mode)
    else:
        mode = 0o666 & ~_current_umask()
    temporary = path.parent / temporary_name(path)
    try:
        fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, named) from None
    try:
        with os.fdopen(fd, "wb") as file:
            write(file)
            file.flush()
            os.fsync(file.fileno())
        os.chmod(temporary, mode)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        if isinstance(exc, OSError):  # named by the user's path, never the temporary's
            raise OSError(exc.errno, exc.strerror or str(exc), named) from None
        raise
    return temporary, path, named
