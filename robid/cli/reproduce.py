"""``robid reproduce``: run a study of the source and print its tables or JSON."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ._common import CLIError, Progress, add_scheduler_options, jsonable

_EPILOG = """examples:
  robid reproduce --list
  robid reproduce table-2.1 --quick
  robid reproduce table-2.1 --seeds 200 --root-seed 1 --scheduler local --json
"""


def run(args: argparse.Namespace) -> int:
    """Run ``robid reproduce``; returns the exit status."""
    from ..reproduce import STUDIES

    if args.list:
        if args.name is not None:
            raise CLIError("reproduce: give either NAME or --list, not both")
        for name in sorted(STUDIES):
            print(f"{name}\t{STUDIES[name].description}".rstrip())
        return 0
    if args.name is None:
        raise CLIError("reproduce: give a study NAME or --list")
    if args.name not in STUDIES:
        raise CLIError(f"reproduce: unknown study {args.name!r}; available: "
                       f"{', '.join(sorted(STUDIES))}")
    study = STUDIES[args.name]
    seeded = study.seeded is not None and study.seeded.summarize is not None
    if not seeded and (args.seeds is not None or args.scheduler != "serial"):
        hint = (f"; its Monte-Carlo over seeds: robid montecarlo {args.name}" if study.noisy
                else "")
        raise CLIError(f"reproduce: --seeds and --scheduler apply to the studies that "
                       f"repeat over noise seeds; {args.name} runs one experiment{hint}")
    if seeded:
        return _run_seeded(args, study)
    bar = Progress(args, 1, f"reproduce {args.name}")
    bar.step("running")
    result = study.run(quick=bool(args.quick))
    bar.close()
    _print(args, study, result)
    return 0


def _run_seeded(args: argparse.Namespace, study: Any) -> int:
    from ..executor import open_executor
    from ..montecarlo import spawn_seeds

    assert study.seeded is not None
    seeds = (None if args.seeds is None else spawn_seeds(args.root_seed, args.seeds))
    n = len(seeds) if seeds is not None else len(study.seeded.default_seeds(bool(args.quick)))
    with open_executor(args.scheduler, n_workers=args.workers) as ex:
        bar = Progress(args, n, f"reproduce {args.name} ({ex.label})")
        result = study.run(quick=bool(args.quick), executor=ex, seeds=seeds,
                           progress=bar.advance)
        bar.close()
    if seeds is not None:
        result["seeds"] = f"numpy.random.SeedSequence({args.root_seed}).spawn({args.seeds})"
    _print(args, study, result)
    return 0


def _print(args: argparse.Namespace, study: Any, result: dict[str, Any]) -> None:
    if args.json:
        print(json.dumps(result, indent=2, default=jsonable))
    else:
        print(study.render(result))


def register(sub: Any) -> None:
    """Register ``reproduce`` on the subparsers ``sub``."""
    rep = sub.add_parser("reproduce", help="reproduce a study of the source", epilog=_EPILOG,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    rep.add_argument("name", nargs="?", default=None, help="study name (see --list)")
    rep.add_argument("--list", action="store_true", help="list the studies")
    rep.add_argument("--json", action="store_true", help="print JSON")
    rep.add_argument("--quick", action="store_true", help="reduced version")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    rep.add_argument("--seeds", default=None, type=int, metavar="N",
                     help="noisy studies: N seeds spawned from --root-seed instead of the "
                          "study's own seeds")
    add_scheduler_options(rep, "serial")
    rep.set_defaults(func=run)
