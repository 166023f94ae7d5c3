"""Helpers shared by subcommands: options, navigator names, and the scenario inputs (loaded by
the library, harness.inputs)."""

from __future__ import annotations

from pathlib import Path

from harness.inputs import INPUT_FORMS, load_input, load_inputs  # noqa: F401  (the commands' inputs)
from mvff.scenario import NavigatorKind

# The built-ins, for `mvff import` (a situation's own ship gets a built-in navigator there).
NAVIGATOR_NAMES = [k.value for k in NavigatorKind]
NAVIGATOR_HELP = ("a registered name (`mvff navigators` lists them), package.module:Class or "
                  "path/to/file.py:Class; an unknown or broken one is exit 2")


def navigator_spec(text: str) -> str:
    """argparse type of `--navigator`: the spec as given. It is resolved with the other inputs
    (an unknown or broken one is exit 2, reported together with the bad files, and the message
    lists the registered navigators), not while the command line is parsed."""
    return text


def add_plugin_options(parser) -> None:
    """`--allow-plugin SPEC` and `--trust-files`: which unregistered navigators (code to import)
    the scenario files may name (harness.inputs.PluginPolicy)."""
    parser.add_argument("--allow-plugin", action="append", default=[], metavar="SPEC",
                        help="let the scenario files name this module:Class or path.py:Class navigator "
                             "(repeat for several); without it a file may name registered navigators only")
    parser.add_argument("--trust-files", action="store_true",
                        help="let the scenario files name any navigator spec, code to import included")


def plugin_policy(args):
    from harness.inputs import PluginPolicy

    return PluginPolicy(frozenset(args.allow_plugin), args.trust_files)


def add_stored_run_options(parser) -> None:
    """DIR and the stored runs it names (`--run-id`, `--where`, `--campaign`): harness.storage.record.stored_runs."""
    parser.add_argument("dir", type=Path, help="an --out directory (of mvff run, campaign or nightly)")
    parser.add_argument("--run-id", action="append", default=[], metavar="ID",
                        help="a stored run id; repeat for several")
    parser.add_argument("--where", metavar="SQL",
                        help="a SQL condition on the runs view, e.g. \"collision and navigator = 'mvff'\"")
    parser.add_argument("--campaign", metavar="NAME", help="only runs of this campaign (when a run id is in several)")


def add_rule_base_option(parser) -> None:
    """`--rule-base NAME`: the fuzzy rule base of every scenario that names none in its navigator."""
    from mvff.fuzzy import DEFAULT_RULE_BASE, rule_base_names

    parser.add_argument("--rule-base", choices=rule_base_names(), metavar="NAME",
                        help=f"MVFF rule base for scenarios that name none ({', '.join(rule_base_names())}; "
                             f"default {DEFAULT_RULE_BASE}); its name and hash enter every run id")


def context_factory(args):
    """A picklable HarnessContext factory for the selected rule base (campaign workers build their own)."""
    import functools

    from harness.pipeline import HarnessContext

    name = getattr(args, "rule_base", None)
    return HarnessContext.default if name is None else functools.partial(HarnessContext.for_rule_base, name)


def add_oracles_option(parser) -> None:
    """`--oracles FILE`: the oracle profile that judges the runs (harness.oracles.config)."""
    parser.add_argument("--oracles", type=Path, metavar="FILE",
                        help="oracle profile TOML setting every threshold (default: the packaged "
                             "profile harness/data/oracles_default.toml)")


def max_errors(text: str) -> int | None:
    """argparse type of `--max-errors`: a count >= 1, or `all` (None: no limit)."""
    import argparse

    if text == "all":
        return None
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 1 or 'all', got {text!r}")
    return value


def add_max_errors_option(parser, default=None) -> None:
    """`--max-errors N|all`: how many input errors to list (the rest are counted). On `mvff` itself
    with the default; on a subcommand without one, so `mvff run ... --max-errors all` works too
    (argparse would otherwise reset it to the subcommand's default)."""
    import argparse

    parser.add_argument("--max-errors", type=max_errors, metavar="N|all",
                        default=argparse.SUPPRESS if default is None else default,
                        help="list at most N input errors, or all of them (default 20); every error is "
                             "found either way")


def open_run_dataset(out):
    """The RunDataset under `out` (None without --out), opened before anything runs: a
    destination that cannot be written fails now, not after the runs."""
    if out is None:
        return None
    from harness.atomic_files import check_output_dir, remove_stale_temporaries
    from harness.storage import RunDataset

    check_output_dir(out)
    remove_stale_temporaries(out)
    return RunDataset(out / "dataset")
