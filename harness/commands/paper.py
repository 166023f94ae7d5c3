"""`mvff paper [--out DIR]`: reproduce the paper's simulations with figures and a summary."""

from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the paper's Simulations A, B and C (figures and summary)",
        description="Run every scenario of scenarios/paper/ and write PNG figures in the style of "
                    "the paper's Figs. 20, 21 and 23-30 plus a summary table.")
    p.add_argument("--out", type=Path, default=Path("reports/paper"), metavar="DIR",
                   help="output directory (default: reports/paper)")
    p.add_argument("--scenarios", type=Path, metavar="DIR",
                   help="folder of the paper's scenario files (default: those installed with mvff, "
                        "the repository's scenarios/paper/)")
    p.set_defaults(handler=main)


def main(args) -> int:
    from harness.paper import run_paper, summary_markdown
    from harness.pipeline import HarnessContext, judge
    from harness.resources import paper_scenarios_dir
    from harness.storage import RunDataset
    from harness.storage.store import McapSelection, store_batch

    ctx = HarnessContext.default()
    from harness.atomic_files import check_output_dir

    check_output_dir(args.out)
    scenario_dir = args.scenarios if args.scenarios is not None else paper_scenarios_dir()
    result = run_paper(args.out, scenario_dir=scenario_dir, ctx=ctx.sim)
    # The runs behind the figures are stored too (campaign "paper"): judged from the same
    # trajectories, never simulated twice.
    dataset = RunDataset(args.out / "dataset")
    for k, (traj, cf) in enumerate(zip(result.trajectories, result.counterfactuals)):
        store_batch(args.out, dataset, judge(traj, ctx, cf), campaign="paper", part_name=f"paper-{k:02d}",
                    mcap=McapSelection.ALL)
    print(summary_markdown(result.rows))
    print(f"{len(result.files)} files (figures and summary) written to {args.out}; "
          f"runs stored under {args.out / 'dataset'}, recordings under {args.out / 'mcap'}")
    return 0
