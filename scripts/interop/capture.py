"""Captures what native libraries print on the process's stdout and stderr.

libcosim (boost.log) and ecos (spdlog) write their logs, including the messages our FMUs send
through the FMI logger callback, straight to file descriptors 1 and 2 from C++; Python's
sys.stdout/sys.stderr never see them. ``captured_output`` points both descriptors at one
temporary file for the duration of a ``with`` block and hands back the text.
"""

from __future__ import annotations

import ctypes
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager

_libc = ctypes.CDLL(None)


class Captured:
    """The text written to fd 1 and 2 inside the block (set when the block exits)."""

    text: str = ""

    def lines(self) -> list[str]:
        return [line for line in self.text.splitlines() if line.strip()]


@contextmanager
def captured_output() -> Iterator[Captured]:
    out = Captured()
    sys.stdout.flush()
    sys.stderr.flush()
    _libc.fflush(None)
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    with tempfile.TemporaryFile(mode="w+b") as sink:
        try:
            for fd in (1, 2):
                os.dup2(sink.fileno(), fd)
            yield out
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            _libc.fflush(None)  # C stdio buffers (spdlog's stdout sink, printf) go to the file
            for fd, copy in saved.items():
                os.dup2(copy, fd)
                os.close(copy)
            sink.seek(0)
            out.text = sink.read().decode(errors="replace")
