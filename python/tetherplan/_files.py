"""Writing files so that readers see the old file or the complete new one, never a part."""

from __future__ import annotations

import contextlib
import os
import pathlib
import tempfile


def save_figure_atomically(figure, out, dpi: int = 110, **savefig_options) -> None:
    """Saves a matplotlib figure as PNG ``out``: written to a temporary file in its directory
    (created if missing), flushed to disk, then renamed over ``out``. The file gets the usual
    permissions (0666 less the umask), not mkstemp's 0600."""
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp",
                                             dir=out.parent)
    try:
        with os.fdopen(descriptor, "wb") as stream:
            figure.savefig(stream, format="png", dpi=dpi, **savefig_options)
            stream.flush()
            os.fsync(stream.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, out)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise
