"""`exo` / `python -m pc_bridge`: the command-line front end of the PC bridge."""
from __future__ import annotations

import argparse
import sys

from pc_bridge.params import ParamError, Params


def cmd_params(args: argparse.Namespace) -> int:
    params = Params.load(args.file)
    print(f"# {params.origin} (hash {params.hash})")
    for name in params.names():
        print(f"{name} = {params.get(name)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="exo", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("params", help="list the model parameter file")
    p.add_argument("--file", help="parameter file (default: params/exo_digit.toml)")
    p.set_defaults(func=cmd_params)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ParamError as err:
        print(f"exo: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
