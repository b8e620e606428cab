"""The command line's streams: stdout carries the command's output alone; warnings wait for the outcome.

:func:`command_streams` wraps one CLI command:

* descriptor 1 is pointed at stderr for the command's duration while
  Python's ``sys.stdout`` keeps writing to the real stdout, so that nothing
  a library writes at the C level (JSBSim's ``cout``) can land among the
  command's output (``--json`` is JSON alone). Skipped when ``sys.stdout``
  is not the process's descriptor 1 (a caller capturing it, e.g. pytest);
* Python warnings (numpy's floating-point ``RuntimeWarning`` among them)
  are held back: after a failure they are dropped, so an error stays one
  line; after a success :func:`report_warnings` prints each once, one line
  each.
"""
from __future__ import annotations

import contextlib
import ctypes
import io
import os
import sys
import warnings


def _flush_c() -> None:
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):   # pragma: no cover
        pass


def _real_stdout() -> bool:
    try:
        return sys.stdout is not None and sys.stdout.fileno() == 1
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        return False


@contextlib.contextmanager
def _stdout_for_output_only():
    if not _real_stdout():
        yield
        return
    old = sys.stdout
    old.flush()
    _flush_c()
    keep = os.dup(1)
    os.dup2(2, 1)
    new = io.TextIOWrapper(io.FileIO(keep, "w", closefd=True), encoding=old.encoding,
                           errors=old.errors, line_buffering=old.line_buffering, write_through=False)
    sys.stdout = new
    try:
        yield
        new.flush()
    finally:
        sys.stdout = old
        _flush_c()
        try:
            os.dup2(new.fileno(), 1)
        finally:
            try:
                new.close()
            except OSError:         # a broken pipe: reported by the flush above
                pass


@contextlib.contextmanager
def command_streams():
    """Yield the list that collects the command's warnings (see the module docstring)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        with _stdout_for_output_only():
            yield caught


def report_warnings(caught, prog: str) -> None:
    """Each distinct warning once, one line on stderr."""
    seen = set()
    for w in caught:
        msg = " ".join(str(w.message).split())
        if msg not in seen:
            seen.add(msg)
            print(f"{prog}: warning: {w.category.__name__}: {msg}", file=sys.stderr)
