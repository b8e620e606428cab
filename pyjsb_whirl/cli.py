"""Command-line interface: ``pyjsb-whirl`` / ``python -m pyjsb_whirl``.

Every user error ends as one line on stderr and exit status 2.
"""
from __future__ import annotations

import argparse
import json
import sys

from .errors import UserError
from .params import NacelleParams, load_toml, nacelle_params, parse_set_options

PROG = "pyjsb-whirl"


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line and exit status 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        raise UserError(message)


def _nacelle_from_args(args) -> NacelleParams:
    table: dict = {}
    if getattr(args, "params", None):
        doc = load_toml(args.params)
        unknown = set(doc) - {"nacelle"}
        if unknown:
            raise UserError(f"{args.params}: unknown table '{sorted(unknown)[0]}'; valid tables: nacelle")
        table = dict(doc.get("nacelle", {}))
    table.update(parse_set_options(getattr(args, "set", None)))
    return nacelle_params(table)


def _cmd_flutter(args) -> int:
    from . import flutter

    p = _nacelle_from_args(args)
    if args.model != "isolated":
        raise UserError(f"unknown model '{args.model}'; valid models: isolated")
    res = flutter.critical_speed(p)
    if args.json:
        print(json.dumps({
            "model": "isolated",
            "critical_speed_mps": round(res.critical_speed_mps, 6),
            "frequency_rad_s": round(res.frequency_rad_s, 6),
            "frequency_hz": round(res.frequency_rad_s / (2 * 3.141592653589793), 6),
            "mode": res.mode,
            "params": p.as_dict(),
        }))
        return 0
    print(f"isolated nacelle (aircraft held fixed): whirl flutter at "
          f"{res.critical_speed_mps:.4f} m/s, {res.frequency_rad_s:.3f} rad/s, {res.mode} whirl")
    print(f"{'V m/s':>8} {'backward zeta':>14} {'w rad/s':>9} {'forward zeta':>13} {'w rad/s':>9}")
    vc = res.critical_speed_mps
    for v in sorted({0.0, 0.25 * vc, 0.5 * vc, 0.75 * vc, vc, 1.25 * vc}):
        ms = {m.direction: m for m in flutter.modes(p, v)}
        b, f = ms.get("backward"), ms.get("forward")
        cells = [f"{m.damping_ratio:14.4f} {m.frequency_rad_s:9.2f}" if m else f"{'-':>14} {'-':>9}" for m in (b, f)]
        print(f"{v:8.2f} {cells[0]} {cells[1]}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Whirl flutter of a twin prop-rotor aircraft in JSBSim")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)

    def common(sp):
        sp.add_argument("--params", metavar="FILE", help="TOML file with a [nacelle] table of overrides")
        sp.add_argument("--set", action="append", metavar="NAME=VALUE", help="override one parameter (repeatable)")
        sp.add_argument("--json", action="store_true", help="print one JSON object")

    fl = sub.add_parser("flutter", help="critical whirl-flutter speed")
    fl.add_argument("--model", default="isolated", help="isolated (aircraft held fixed)")
    common(fl)
    fl.set_defaults(func=_cmd_flutter)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            raise UserError("missing command; try 'pyjsb-whirl flutter --model isolated'")
        return args.func(args)
    except UserError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
