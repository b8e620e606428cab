"""JSBSim's own messages: never on stdout, folded into the one-line error when a call fails.

JSBSim reports through a logger (``jsbsim.set_logger``, one per thread)
whose default prints to Python's ``sys.stdout``, and its C++ code may also
write to descriptors 1 and 2 directly: with ``--json`` that broke the
output, and a failing script printed its reason on stdout, then a
traceback. :func:`jsbsim_calls` wraps a function that drives JSBSim:

* while it runs, JSBSim's log records are collected by :class:`_Collector`
  (JSBSim keeps one logger per thread) and, in the main thread,
  descriptors 1 and 2 go to a temporary file;
* if it raises a JSBSim exception, that becomes a
  :class:`~pyjsb_whirl.core.errors.UserError` with JSBSim's message on one
  line; a ``UserError`` raised meanwhile gets JSBSim's message appended;
* if it succeeds, JSBSim's messages from level INFO up (a script's
  ``<notify>`` output, warnings) and anything written to the descriptors go
  to stderr, each line prefixed ``JSBSim:``; never to stdout.

Calls nest (the inner capture hands its text to the outer one).
"""
from __future__ import annotations

import ctypes
import functools
import os
import re
import sys
import tempfile
import threading

import jsbsim

from ..core.errors import UserError

MAX_GIST = 300
_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def _flush_c_streams() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):   # pragma: no cover - no C library handle (Windows)
        pass


def _flush_python_streams() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):
            pass


class _Capture:
    """Descriptors 1 and 2 sent to a temporary file until :meth:`stop`."""

    def __init__(self):
        self.file = None
        if threading.current_thread() is not threading.main_thread():
            return                  # descriptors are the process's: only the main thread redirects them
        _flush_python_streams()
        _flush_c_streams()
        try:
            self.file = tempfile.TemporaryFile()
            self.saved = (os.dup(1), os.dup(2))
        except OSError:             # no descriptor 1 or 2 to stand in for: nothing to capture
            if self.file is not None:
                self.file.close()
            self.file = None
            return
        os.dup2(self.file.fileno(), 1)
        os.dup2(self.file.fileno(), 2)

    def stop(self) -> str:
        if self.file is None:
            return ""
        _flush_python_streams()
        _flush_c_streams()
        os.dup2(self.saved[0], 1)
        os.dup2(self.saved[1], 2)
        for fd in self.saved:
            os.close(fd)
        self.file.seek(0)
        text = self.file.read().decode("utf-8", "replace")
        self.file.close()
        self.file = None
        return _ANSI.sub("", text)


_LOGGER_API = hasattr(jsbsim, "set_logger") and hasattr(jsbsim, "FGLogger")


class _Collector(jsbsim.FGLogger if _LOGGER_API else object):
    """A JSBSim logger that keeps its records: (level, "file:line" or "", text)."""

    def __init__(self):
        super().__init__()
        self.records: list[tuple[int, str, str]] = []
        self._level, self._where, self._parts = 0, "", []

    def set_level(self, level) -> None:
        self._level, self._where, self._parts = int(level), "", []

    def file_location(self, filename, line) -> None:
        self._where = f"{filename}:{line}"

    def message(self, message) -> None:
        self._parts.append(str(message))

    def format(self, format) -> None:   # noqa: A002 - JSBSim's name
        pass

    def flush(self) -> None:
        text = "".join(self._parts).strip()
        if text:
            self.records.append((self._level, self._where, text))
        self._parts = []

    def text(self, min_level: int = 0) -> str:
        return "\n".join(f"{w}: {t}" if w else t for lv, w, t in self.records if lv >= min_level)


class _Logging:
    """:class:`_Collector` installed for this thread until :meth:`stop`."""

    INFO = int(jsbsim.LogLevel.INFO) if _LOGGER_API else 2
    WARN = int(jsbsim.LogLevel.WARN) if _LOGGER_API else 3

    def __init__(self):
        self.collector = _Collector() if _LOGGER_API else None
        if self.collector is not None:
            self.previous = jsbsim.get_logger()
            jsbsim.set_logger(self.collector)

    def stop(self, min_level: int = 0) -> str:
        if self.collector is None:
            return ""
        self.collector.flush()
        jsbsim.set_logger(self.previous)
        text, self.collector = self.collector.text(min_level), None
        return text


def gist(text: str) -> str:
    """JSBSim's message on one line: its non-empty lines joined by '; ', whitespace collapsed."""
    lines = [" ".join(line.split()) for line in text.splitlines()]
    out = "; ".join(line for line in lines if line)
    return out if len(out) <= MAX_GIST else out[:MAX_GIST - 3] + "..."


def jsbsim_calls(fn):
    """Decorator: ``fn`` drives JSBSim; its messages and exceptions are handled as the module says."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        log = _Logging()
        cap = _Capture()

        def stop(min_level: int = 0) -> str:
            return "\n".join(t for t in (cap.stop(), log.stop(min_level)) if t.strip())

        try:
            result = fn(*args, **kwargs)
        except jsbsim.BaseError as exc:
            said = gist(stop(_Logging.WARN))
            own = gist(str(exc)) or type(exc).__name__
            more = f" ({said})" if said and said not in own and own not in said else ""
            raise UserError(f"JSBSim: {own}{more}") from None
        except UserError as exc:
            said = gist(stop(_Logging.WARN))
            if said and said not in str(exc):
                raise UserError(f"{exc} (JSBSim: {said})") from None
            raise
        except BaseException:
            stop()
            raise
        said = stop(_Logging.INFO)          # a script's <notify> output among it
        for line in said.splitlines():
            line = " ".join(line.split())
            if line:                    # (an inner call's lines are prefixed already)
                print(line if line.startswith("JSBSim: ") else f"JSBSim: {line}", file=sys.stderr)
        return result
    return wrapper
