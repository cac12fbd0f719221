"""Writing outputs so that readers see the old ones or the complete new ones, never a part.

Temporaries live beside their target, hidden, as ``.NAME.tmp-PID-RANDOM`` (the C library's
atomic writes use the same pattern); :func:`remove_stale_temporaries` removes those of
processes that no longer run (a run killed by SIGKILL cannot clean up after itself). Every file
gets 0666 and every directory 0777, less the umask, as ``open`` and ``mkdir`` give them.
"""

from __future__ import annotations

import contextlib
import os
import pathlib
import re
import shutil
import tempfile


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def file_mode() -> int:
    """The mode a new file gets from ``open``: 0666 less the umask."""
    return 0o666 & ~_umask()


def directory_mode() -> int:
    """The mode a new directory gets from ``mkdir``: 0777 less the umask."""
    return 0o777 & ~_umask()


def temporary_prefix(target: pathlib.Path) -> str:
    """The name prefix of this process's temporaries for ``target``."""
    return f".{target.name}.tmp-{os.getpid()}-"


_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.tmp-(?P<pid>\d+)-")


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process
    return True


def remove_stale_temporaries(target) -> None:
    """Removes the temporaries of ``target`` (files or directories) left by processes that no
    longer run; those of running processes (a concurrent run) stay."""
    target = pathlib.Path(target)
    with contextlib.suppress(FileNotFoundError, NotADirectoryError):
        for entry in target.parent.iterdir():
            match = _TEMPORARY.match(entry.name)
            if match is None or match["name"] != target.name or _running(int(match["pid"])):
                continue
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry, ignore_errors=True)
            else:
                with contextlib.suppress(FileNotFoundError):
                    entry.unlink()


def write_atomically(out, write) -> None:
    """Writes file ``out`` with ``write(stream)`` (a binary stream): into a temporary file in
    its directory (created if missing), flushed to disk, then renamed over ``out``. The file
    gets the usual permissions (0666 less the umask), not mkstemp's 0600. ``write`` may be
    bytes instead of a function."""
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=temporary_prefix(out), dir=out.parent)
    try:
        with os.fdopen(descriptor, "wb") as stream:
            if isinstance(write, bytes):
                stream.write(write)
            else:
                write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, file_mode())
        os.replace(temporary, out)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise


def read_csv_table(path, header: list, what: str):
    """The numbers of CSV file ``path`` as a 2-D float array, after checking that its first
    line is ``header``. :raises ValueError: naming the file, when the header is not ``header``
    ("not a ``what``") or a row is not numbers."""
    import numpy as np

    path = pathlib.Path(path)
    with open(path) as f:
        found = f.readline().strip()
        if found != ",".join(header):
            raise ValueError(f"{path}: not a {what} (header {found[:60]!r})")
        try:
            return np.loadtxt(f, delimiter=",", ndmin=2)
        except ValueError as error:
            raise ValueError(f"{path}: {error}") from None


def save_figure_atomically(figure, out, dpi: int = 110, **savefig_options) -> None:
    """Saves a matplotlib figure as PNG ``out`` atomically (:func:`write_atomically`). zlib
    level 3 unless ``pil_kwargs`` says otherwise: a third of the time of level 6 (Pillow's
    default) per figure, files about 30 % larger."""
    savefig_options.setdefault("pil_kwargs", {"compress_level": 3})
    write_atomically(out, lambda stream: figure.savefig(stream, format="png", dpi=dpi,
                                                        **savefig_options))


class OutputDirectory:
    """A set of outputs that replaces directory ``target`` as a whole.

    Files are written into :attr:`path`, a temporary directory beside the target; :meth:`commit`
    renames it into place. Used as a context manager, leaving without a commit (an error, an
    interrupt, or nothing worth writing) removes the temporary directory and leaves the old
    outputs untouched. Replacing an existing target takes two renames (the old one aside, the
    new one in) and then removes the old: between the renames, a few microseconds, the target
    is absent; a SIGKILL there leaves both as hidden temporaries, which the next run removes.
    """

    def __init__(self, target):
        self.target = pathlib.Path(target)
        if self.target.exists() and not self.target.is_dir():
            raise NotADirectoryError(f"{self.target} exists and is not a directory")
        self.target.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(self.target)
        self.path = self._new_temporary()

    def _new_temporary(self) -> pathlib.Path:
        path = pathlib.Path(tempfile.mkdtemp(prefix=temporary_prefix(self.target),
                                             dir=self.target.parent))
        os.chmod(path, directory_mode())
        return path

    def commit(self) -> None:
        """Puts the written set in the target's place (the old set, if any, is removed)."""
        old = None
        if self.target.exists():
            old = self._new_temporary()  # an empty directory: rename(2) replaces it
            os.rename(self.target, old)
        os.rename(self.path, self.target)
        self.path = None
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def discard(self) -> None:
        if self.path is not None:
            shutil.rmtree(self.path, ignore_errors=True)
            self.path = None

    def __enter__(self) -> "OutputDirectory":
        return self

    def __exit__(self, *exc_info) -> None:
        self.discard()
