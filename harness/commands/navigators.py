"""`mvff navigators`: the navigators available, with version and where each comes from."""

from __future__ import annotations

import sys


def register(sub) -> None:
    p = sub.add_parser("navigators", help="list the registered navigators (name, version, source)",
                       description="List the navigators registered in the entry-point group mvff.navigators "
                                   "(the built-ins and installed plugins), with version and source. Any "
                                   "package.module:Class or path/to/file.py:Class is accepted too; name one "
                                   "with --spec to check it loads.")
    p.add_argument("--spec", action="append", metavar="SPEC", help="also load and describe this spec; repeatable")
    p.set_defaults(handler=main)


def main(args) -> int:
    from mvff.navigators.registry import NavigatorLoadError, available_navigators, describe

    rows = available_navigators()
    broken = [r for r in rows if isinstance(r, NavigatorLoadError)]
    for spec in args.spec or ():
        rows.append(describe(spec))      # a bad spec is NavigatorLoadError: exit 2 with the listing
    print(f"{'name':<16} {'version':<8} source")
    for r in rows:
        if isinstance(r, NavigatorLoadError):
            print(f"{r.spec:<16} {'-':<8} BROKEN: {r.problem}")
        else:
            print(f"{r.name:<16} {r.version:<8} {r.source}")
    if broken:
        print(f"mvff: {len(broken)} registered navigator(s) fail to load", file=sys.stderr)
        return 2
    return 0
