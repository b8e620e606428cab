"""Printing of a benchmark's result: one JSON object, or a table of name and value."""
from __future__ import annotations

import json


def emit(res: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(res))
        return
    width = max(len(k) for k in res) + 4
    for k, v in res.items():
        print(f"{k:{width}s} {v:10.2f}" if isinstance(v, float) else f"{k:{width}s} {v:>10}")
