"""The cost of one MCAP recording: the original writer and the present one side by side (issue 23).

The same runs (one generated batch of mvff runs, the campaigns' kinds) are recorded in turn by:

- `today`: the reference writer (`write_run_mcap(reference=True)`, `mcap_reference`: Foxglove
  message objects built step by step on the SDK's typed channels, format 2: each whole track and
  path re-sent at every update) with the installed-version look-ups uncached before every
  recording and the SDK's default writer options: the writer before issue 23;
- `reference`: the same writer with those look-ups cached and the present container options;
- `present`: `write_run_mcap` (every per-step message encoded for all steps and ships at once,
  `pbprog`; the tracks and path in two parts since format 3, the metrics as protobuf since
  format 4), one call a recording;
- `present, 10 a call`: the same runs' recordings by `write_recordings` calls of 10 runs each,
  as a campaign writes its 10 most severe runs (re-simulated as one batch; a night's whole set)
  and `mvff record` a selection (the per-step messages of runs with one number of target slots
  encoded together; more runs a call cost less each: a campaign's units write their collisions,
  about 33 a unit for MVFF's 10,000 encounters, and with `--mcap all` a whole batch, a call);
  checked byte-identical to `present`'s, file by file.

Each writer first records one run untimed (a fresh checkout compiles numba's caches then).
The writers alternate run by run, and the 10-a-call writer chunk by chunk (a chunk's runs in
one call before or after the same runs one by one) so the machine's load falls on all of them
alike. Before any
timing counts, every `present` recording is checked to show what its `reference` twin shows at
every message time (`harness.storage.recording_state.first_difference`: per-step topics byte
for byte, tracks and path point for point); runs longer than `track_points_max` steps, where
the present format keeps one stride for the whole run, are checked equal at their end and counted.

Also printed: per topic, messages, raw KiB and zstd KiB (the topic's messages of each recording
compressed alone, level 3) per recording, for both formats; and the CPU of the present writer's
stages on the same runs (the private encoders called alone, and the container,
`mcap_container`, writing the finished messages into a file), with the foxglove SDK's writer
logging the same messages beside it (the container before it). Run:

    python -m benchmarks.recording_cost [--count 40] [--rounds 2] [--seed 21] [--write docs/recordings.md]

With --write, the measured block of docs/recordings.md is replaced (stamped with the command,
commit, date and machine); `make docs` runs it (harness.experiments.docs_blocks).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

__all__ = ["END", "START", "WRITERS", "block", "main", "measure", "render"]

WRITERS = ("today", "reference", "present")
# The same runs' recordings by write_recordings calls of PER_CALL runs each: a campaign's most
# severe set (`mcap_worst_n`, re-simulated as one batch and written in one call), a night's whole.
PER_CALL = 10
BATCHED = f"present, {PER_CALL} a call"
START = "<!-- recording-cost:start (python -m benchmarks.recording_cost --write docs/recordings.md) -->"
END = "<!-- recording-cost:end -->"


def _messages(path: Path) -> list[tuple[str, Any, int, bytes]]:
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        return [(c.topic, s, m.log_time, bytes(m.data)) for s, c, m in make_reader(fh).iter_messages(log_time_order=False)]


def _sdk_default_options():
    """The writer options of the recordings before issue 23: the SDK's defaults (1 MiB chunks,
    compression on the SDK's threads)."""
    from foxglove.mcap import MCAPWriteOptions

    return MCAPWriteOptions()


def _relog(path: Path, messages) -> None:
    """The SDK container alone: the finished messages logged into a new file, by the native log
    calls in one C-level loop, as the writer logged them before `mcap_container`."""
    import collections
    import itertools
    import operator

    import foxglove
    from harness.storage import mcap_writer

    ctx = foxglove.Context()
    writer = foxglove.open_mcap(str(path), allow_overwrite=True, context=ctx, writer_options=mcap_writer.writer_options())
    channels: dict[str, Any] = {}
    for topic, schema, _, _ in messages:
        if topic not in channels:
            channels[topic] = foxglove.Channel(topic, schema=foxglove.Schema(
                name=schema.name, encoding=schema.encoding, data=schema.data),
                message_encoding="protobuf" if schema.encoding == "protobuf" else "json", context=ctx).base.log
    logs = [channels[topic] for topic, _, _, _ in messages]
    collections.deque(map(operator.call, logs, [d for _, _, _, d in messages], [t for _, _, t, _ in messages],
                          itertools.repeat(None)), maxlen=0)
    writer.close()


def _container_inputs(messages) -> tuple:
    """The finished messages as the container takes them (topics, topic per message, log times,
    spans of one blob): built outside the timed part, as the writer builds them from its rows."""
    import numpy as np

    from harness.storage.mcap_container import Messages, Topic

    topics: dict[str, int] = {}
    listed: list[Topic] = []
    for topic, schema, _, _ in messages:
        if topic not in topics:
            topics[topic] = len(listed)
            listed.append(Topic(topic, "protobuf" if schema.encoding == "protobuf" else "json", schema.name,
                                schema.encoding, schema.data))
    return (listed, np.array([topics[t] for t, _, _, _ in messages]), np.array([t for _, _, t, _ in messages]),
            Messages.of([d for _, _, _, d in messages]))


def _rewrite(path: Path, inputs) -> None:
    """The present container alone (`mcap_container`): the finished messages written into a new file."""
    from harness.storage.mcap_container import write_mcap

    path.unlink(missing_ok=True)
    write_mcap(path, *inputs, library="recording_cost")


def _stages(result, n: int, tmp: Path, paths: list[Path]) -> tuple[dict[str, float], float]:
    """CPU seconds, summed over the runs, of the present writer's stages called alone; and of the
    SDK's writer logging the same finished messages, for comparison (the container before
    `mcap_container`)."""
    import foxglove.messages as msg

    from harness.storage import mcap_writer as mw

    o = mw.McapOptions()
    traj = result.trajectory
    cpu: dict[str, float] = defaultdict(float)
    sdk_s = 0.0
    for i in range(n):
        c0 = time.process_time()
        slots = [m for m in range(traj.max_targets) if traj.target_present[i, m]]
        cpa = {"tcpa_min": result.cpa.tcpa_min[i], "dcpa_nm": result.cpa.dcpa_nm[i]}
        run = mw._run_steps(traj, i, cpa, slots, list(result.encounters[i]), o)
        group = mw._group([run], [i])       # the run alone, as `present` encodes it
        s = mw._Scene(msg, o)
        c1 = time.process_time()
        modes = mw._Modes.of(run.modes)
        own_labels, target_labels = mw._labels(group, modes)
        mw._ship_messages(s, group, own_labels, target_labels)
        c2 = time.process_time()
        mw._tf_messages(msg, group)
        mw._fix_messages(group)
        c3 = time.process_time()
        mw._metrics_messages(traj, group, modes)
        c4 = time.process_time()
        mw._group_tracks(s, group, o)
        c5 = time.process_time()
        messages = _messages(paths[i])
        inputs = {_rewrite: _container_inputs(messages), _relog: messages}
        # The container and the SDK in turn, run by run, so the two meet the same load.
        first, second = (_rewrite, _relog) if i % 2 == 0 else (_relog, _rewrite)
        c6 = time.process_time()
        first(tmp / "relog.mcap", inputs[first])
        c7 = time.process_time()
        second(tmp / "relog.mcap", inputs[second])
        c8 = time.process_time()
        container, sdk = (c7 - c6, c8 - c7) if first is _rewrite else (c8 - c7, c7 - c6)
        for name, dt in (("run arrays", c1 - c0), ("ships scene (with labels)", c2 - c1),
                         ("frame transform + fix", c3 - c2), ("metrics (protobuf)", c4 - c3), ("tracks + path", c5 - c4),
                         ("container: lay out the finished messages, compress, write", container)):
            cpu[name] += dt
        sdk_s += sdk
    return dict(cpu), sdk_s


def measure(count: int = 40, rounds: int = 2, seed: int = 21) -> dict[str, Any]:
    """Record `count` generated mvff runs `rounds` times with each writer, alternating; see the
    module docstring. Raises SystemExit when a present recording shows other content."""
    from harness.campaign import CampaignConfig
    from harness.campaign.runner import unit_scenarios
    from harness.pipeline import HarnessContext, evaluate_batch
    from harness.storage import mcap_writer, schema
    from harness.storage.record import RecordingInputs, write_recordings
    from harness.storage.recording_state import difference_across_formats

    config = CampaignConfig(count=count, seed=seed, navigators=("mvff",), batch_size=count)
    result = evaluate_batch(unit_scenarios(config, config.units()[0]), HarnessContext.default())
    rows = result.run_rows()
    n = result.trajectory.n_scenarios
    active = result.trajectory.active()[:n].sum(axis=1)
    max_points = mcap_writer.McapOptions().track_points_max
    cpu = {w: 0.0 for w in (*WRITERS, BATCHED)}
    wall = {w: 0.0 for w in (*WRITERS, BATCHED)}
    size = {w: 0 for w in (*WRITERS, BATCHED)}
    topics: dict[str, dict[str, list[float]]] = {w: defaultdict(lambda: [0, 0, 0]) for w in ("reference", "present")}
    same, long_runs = 0, 0

    def write(path: Path, i: int, writer: str) -> None:
        stored = {**rows[i], "passed": result.passed[i]}
        inputs = RecordingInputs.of_batch(result, i)
        options = mcap_writer.writer_options
        if writer == "today":
            schema._versions.cache_clear()
            mcap_writer._dist_version.cache_clear()
            mcap_writer.writer_options = _sdk_default_options
        try:
            write_recordings([(path, inputs, stored)], reference=writer != "present")
        finally:
            mcap_writer.writer_options = options

    def write_chunk(rnd: int, runs: range) -> list[Path]:
        """Runs `runs` in one call, as a campaign writes its most severe set."""
        items = [(tmp / f"batched-{rnd}-{i}.mcap", RecordingInputs.of_batch(result, i),
                  {**rows[i], "passed": result.passed[i]}) for i in runs]
        w0, c0 = time.perf_counter(), time.process_time()
        paths = write_recordings(items)
        cpu[BATCHED] += time.process_time() - c0
        wall[BATCHED] += time.perf_counter() - w0
        size[BATCHED] += sum(p.stat().st_size for p in paths)
        return paths

    def write_alone(rnd: int, i: int) -> dict[str, Path]:
        paths = {}
        for writer in (WRITERS if (i + rnd) % 2 == 0 else WRITERS[::-1]):
            path = paths[writer] = tmp / f"{writer}-{rnd}-{i}.mcap"
            w0, c0 = time.perf_counter(), time.process_time()
            write(path, i, writer)
            cpu[writer] += time.process_time() - c0
            wall[writer] += time.perf_counter() - w0
            size[writer] += path.stat().st_size
        return paths

    def check(i: int, paths: dict[str, Path]) -> None:
        """The present recording shows its reference twin's content; the topic table's counts."""
        nonlocal same, long_runs
        diff = difference_across_formats(paths["present"], paths["reference"], active[i], max_points)
        if diff is not None:
            raise SystemExit(f"run {i}: the present recording shows other content: {diff}")
        if active[i] <= max_points:
            same += 1
        else:
            long_runs += 1
        for writer in ("reference", "present"):
            by_topic: dict[str, list[bytes]] = defaultdict(list)
            for topic, _, _, data in _messages(paths[writer]):
                by_topic[topic].append(data)
            for topic, items in by_topic.items():
                row = topics[writer][topic]
                row[0] += len(items)
                row[1] += sum(map(len, items))
                row[2] += len(zstd.compress(b"".join(items)))

    import zstandard

    zstd = zstandard.ZstdCompressor(level=3)
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        kept: list[Path] = []
        # Untimed first: a fresh checkout compiles the present writer's numba loop into its cache
        # on its first recording, a one-off per checkout, not a cost of each recording.
        for writer in WRITERS:
            write(tmp / f"warm-{writer}.mcap", 0, writer)
        for rnd in range(rounds):
            # Chunk by chunk (the runs of one 10-a-call call): the chunk's runs one by one with
            # each writer, and the chunk in one call, before or after them in turn, so that all
            # four writers meet the machine's load of the same few seconds.
            for c, start in enumerate(range(0, n, PER_CALL)):
                chunk = range(start, min(start + PER_CALL, n))
                batched_first = (c + rnd) % 2 == 1
                batched = write_chunk(rnd, chunk) if batched_first else []
                alone = [write_alone(rnd, i) for i in chunk]
                if not batched_first:
                    batched = write_chunk(rnd, chunk)
                for i, paths in zip(chunk, alone):
                    if rnd == 0:
                        check(i, paths)
                        if batched[i - start].read_bytes() != paths["present"].read_bytes():
                            raise SystemExit(f"run {i}: the recording written {PER_CALL} a call differs from the "
                                             "one alone")
                        kept.append(paths["present"])
                    for writer, path in paths.items():
                        if not (rnd == 0 and writer == "present"):
                            path.unlink()
                for path in batched:
                    path.unlink()
        stages, sdk_s = _stages(result, n, tmp, kept)
    k = n * rounds
    return {
        "count": count, "rounds": rounds, "seed": seed, "runs": n, "steps_per_run": float(active.mean()),
        "same_content": same, "long_runs": long_runs, "max_points": max_points,
        "cpu_ms": {w: v / k * 1e3 for w, v in cpu.items()}, "wall_ms": {w: v / k * 1e3 for w, v in wall.items()},
        "kib": {w: v / k / 1024 for w, v in size.items()},
        "topics": {w: {t: [v / n for v in row] for t, row in by.items()} for w, by in topics.items()},
        "stages_ms": {name: v / n * 1e3 for name, v in stages.items()},
        "sdk_container_ms": sdk_s / n * 1e3,
    }


def render(m: dict[str, Any]) -> list[str]:
    """Markdown lines of a measurement."""
    cpu, base = m["cpu_ms"], m["cpu_ms"]["today"]
    lines = [f"{m['runs']} generated mvff runs (seed {m['seed']}, {m['steps_per_run']:.0f} active steps per run on "
             f"average), each recorded {m['rounds']} time(s) by each writer, alternating.",
             f"Same content (`recording_state`, every message time): {m['same_content']} of {m['runs']} runs; "
             f"{m['long_runs']} run(s) longer than {m['max_points']} steps checked equal at their end.",
             "",
             "| writer | CPU ms per recording | wall ms per recording | KiB per recording | today / this (CPU) |",
             "|---|---:|---:|---:|---:|"]
    for w in cpu:
        lines.append(f"| {w} | {cpu[w]:.1f} | {m['wall_ms'][w]:.1f} | {m['kib'][w]:.0f} | {base / cpu[w]:.2f}x |")
    lines += ["", "Per topic and recording (zstd: the topic's messages of one recording compressed alone, level 3):", "",
              "| topic | messages, format 2 | raw KiB, format 2 | zstd KiB, format 2 | messages, format 4 | "
              "raw KiB, format 4 | zstd KiB, format 4 |",
              "|---|---:|---:|---:|---:|---:|---:|"]
    ref, new = m["topics"]["reference"], m["topics"]["present"]
    total = {w: [0.0, 0.0, 0.0] for w in ("reference", "present")}
    for topic in sorted(set(ref) | set(new), key=lambda t: -(new.get(t, [0, 0, 0])[1] + ref.get(t, [0, 0, 0])[1])):
        a, b = ref.get(topic, [0, 0, 0]), new.get(topic, [0, 0, 0])
        for w, row in (("reference", a), ("present", b)):
            total[w] = [x + y for x, y in zip(total[w], row)]
        cells = [f"{a[0]:.0f}", f"{a[1] / 1024:.1f}", f"{a[2] / 1024:.1f}", f"{b[0]:.0f}", f"{b[1] / 1024:.1f}",
                 f"{b[2] / 1024:.1f}"]
        lines.append(f"| `{topic}` | " + " | ".join(c if c not in ("0", "0.0") else "-" for c in cells) + " |")
    a, b = total["reference"], total["present"]
    lines.append(f"| **all** | {a[0]:.0f} | {a[1] / 1024:.1f} | {a[2] / 1024:.1f} | {b[0]:.0f} | {b[1] / 1024:.1f} | "
                 f"{b[2] / 1024:.1f} |")
    lines += ["", "CPU of the present writer's stages, called alone on the same runs:", "",
              "| stage | CPU ms per recording |", "|---|---:|"]
    lines += [f"| {name} | {v:.2f} |" for name, v in m["stages_ms"].items()]
    lines.append(f"| sum of the stages | {sum(m['stages_ms'].values()):.2f} |")
    container = next(v for name, v in m["stages_ms"].items() if name.startswith("container"))
    sdk = m["sdk_container_ms"]
    lines += ["", f"A tenth of today's CPU is {base / 10:.2f} ms per recording; the container writing the present "
              f"writer's finished messages alone (no encoding) takes {container:.2f} ms of it "
              f"({container / (base / 10) * 100:.0f} %). The foxglove SDK's writer, which wrote them before "
              f"`mcap_container`, took {sdk:.2f} ms for the same messages in the same loop "
              f"({sdk / container:.2f}x the container's)."]
    return lines


def block(m: dict[str, Any], command: str) -> str:
    """The docs block of a measurement: markers, stamp, verdict, tables."""
    from harness.experiments.readme_block import stamp

    cpu = m["cpu_ms"]
    ratio = cpu["today"] / cpu[BATCHED]
    verdict = "met" if ratio >= 10 else "**not met**"
    return "\n".join([START, "", stamp(command), "",
                      f"A tenth of the CPU per recording of \"today\", the original writer rebuilt on present "
                      f"helpers (a cheaper yardstick than that code itself, which `recording_then_now` runs): "
                      f"{verdict} for recordings written {PER_CALL} a call (as a campaign writes its most "
                      f"severe runs), today / present, {PER_CALL} a call = **{ratio:.2f}x**; one recording a call, "
                      f"{cpu['today'] / cpu['present']:.2f}x.", "", *render(m), "", END])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=40, help="generated encounters recorded (default 40)")
    parser.add_argument("--rounds", type=int, default=2, help="times each run is recorded by each writer")
    parser.add_argument("--seed", type=int, default=21)
    parser.add_argument("--workers", type=int, default=1, help="accepted for `make docs`; the writers alternate in "
                        "one process")
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    m = measure(args.count, args.rounds, args.seed)
    if args.write is None:
        for line in render(m):
            print(line)
        return 0
    from harness.experiments.readme_block import print_or_write

    command = f"python -m benchmarks.recording_cost --count {args.count} --rounds {args.rounds} --seed {args.seed} " \
              f"--write {args.write}"
    return print_or_write(block(m, command), args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
