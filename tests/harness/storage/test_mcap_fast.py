"""The encoded recording writer against the reference writer: the same messages, byte for byte,
on every topic but the metrics, tracks and path; the same metrics dict at every step.

`write_run_mcap` encodes each per-step message for all steps at once (harness.storage.pbwire);
`reference=True` builds Foxglove message objects step by step on the SDK's typed channels, as
every recording was written before. Both must give the same channels, schemas, message bytes
and log times in the same order, the same attachments and metadata (but the format number), on
real simulated runs (static obstacles, several targets, oracle violations) and on the synthetic
ones. The metrics differ in form by design (format 4 sends them as `mvff.RunMetrics` protobuf,
format 2 as JSON): each step's message decodes to the same dict, every double exact. The tracks
and path differ by design too (format 3 sends them in two parts, format 2 re-sent them whole):
their content is compared in test_recording_state.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from mcap.reader import make_reader

import foxglove.messages as fm

from harness.storage import McapOptions, pbwire as pb, topics, write_run_mcap
from harness.storage.mcap_reader import metrics_decoder

from recording_runs import generated_batch, write_recording
from storage_fakes import fake_cpa, fake_encounters, fake_trajectory


WRITER_KEYS = {"mcap_format"}     # what differs by writer in mvff.versions
TRACK_TOPICS = {topics.TOPIC_SCENE_TRACKS, topics.TOPIC_SCENE_TRACKS_RECENT, topics.TOPIC_PATH,
                topics.TOPIC_PATH_RECENT}


def _content(path):
    """Messages of every topic but the tracks and path (the metrics as their decoded dicts),
    metadata without the format number, attachments; and the format number."""
    decoders = {}

    def message(s, c, m):
        if c.topic != topics.TOPIC_METRICS:
            return (c.topic, c.message_encoding, s.name if s else None, s.data if s else None, m.log_time, m.data)
        if c.id not in decoders:
            decoders[c.id] = metrics_decoder(c.message_encoding, s)
        return (c.topic, s.name, m.log_time, decoders[c.id](m.data))

    with open(path, "rb") as fh:
        reader = make_reader(fh)
        messages = [message(s, c, m) for s, c, m in reader.iter_messages(log_time_order=False)
                    if c.topic not in TRACK_TOPICS]
        meta = [(r.name, {k: v for k, v in r.metadata.items() if k not in WRITER_KEYS})
                for r in reader.iter_metadata()]
        fmt = [r.metadata.get("mcap_format") for r in reader.iter_metadata() if r.name == "mvff.versions"]
        attachments = [(a.name, a.media_type, a.data) for a in reader.iter_attachments()]
    return messages, meta, attachments, fmt


@pytest.fixture(scope="module")
def batch():
    return generated_batch()


def test_generated_runs_give_the_reference_messages_byte_for_byte(batch, tmp_path):
    traj = batch.trajectory
    kinds = set()
    for i in range(traj.n_scenarios):
        fast, ref = _content(write_recording(tmp_path / f"f{i}.mcap", batch, i, False)), \
            _content(write_recording(tmp_path / f"r{i}.mcap", batch, i, True))
        assert fast[0] == ref[0], f"run {i}: messages differ"
        assert fast[1:3] == ref[1:3]
        assert (fast[3], ref[3]) == (["4"], ["2"])
        kinds.add((int(traj.target_present[i].sum()), any(traj.target_static()[i])))
        assert len(fast[0]) > 3 * int(traj.active()[i].sum())
    assert any(n > 1 for n, _ in kinds) and any(static for _, static in kinds), kinds


@pytest.mark.parametrize("max_points", [3, 500])
def test_synthetic_runs_and_thinned_tracks_match(tmp_path, max_points):
    traj = fake_trajectory(4, n_steps=41)
    _, per_target = fake_encounters(traj)
    cpa = fake_cpa(traj)
    options = McapOptions(track_points_max=max_points, track_updates_max=17)
    for i in range(traj.n_scenarios):
        paths = [write_run_mcap(tmp_path / f"{i}-{ref}.mcap", traj, i, tcpa_min=cpa["tcpa_min"][i],
                                dcpa_nm=cpa["dcpa_nm"][i], target_encounters=list(per_target[i]),
                                options=options, reference=ref,
                                oracle_events=[{"name": "goal-reached", "t_min": None, "passed": False}])
                 for ref in (False, True)]
        fast, ref = _content(paths[0]), _content(paths[1])
        assert fast[:3] == ref[:3]


@pytest.mark.parametrize("layout", ["every-step", "some-steps"])
def test_metrics_with_diagnostics_and_speed_commands_match(tmp_path, layout):
    """Diagnostics reported at every step, at some steps and never, speed commands with and
    without values: the protobuf form decodes to the reference's json.dumps dict at every step
    (an unreported diagnostic left out, a missing speed command null)."""
    import dataclasses

    traj = fake_trajectory(3, n_steps=25)
    rng = np.random.default_rng(5)
    shape = traj.own_north_nm.shape
    partly = rng.normal(size=shape)
    if layout == "some-steps":
        partly[:, ::3] = np.nan                   # reported at some steps only
    traj = dataclasses.replace(traj, speed_cmd_kn=np.where(rng.random(shape) < 0.3, np.nan, 12.5),
                               diagnostics={"always": rng.normal(size=shape) * 1e5, "partly": partly,
                                            "never": np.full(shape, np.nan)})
    _, per_target = fake_encounters(traj)
    cpa = fake_cpa(traj)
    for i in range(traj.n_scenarios):
        paths = [write_run_mcap(tmp_path / f"{layout}-{i}-{ref}.mcap", traj, i, tcpa_min=cpa["tcpa_min"][i],
                                dcpa_nm=cpa["dcpa_nm"][i], target_encounters=list(per_target[i]), reference=ref)
                 for ref in (False, True)]
        fast, ref = _content(paths[0]), _content(paths[1])
        assert fast[0] == ref[0]
        metrics = [m[-1] for m in fast[0] if m[0] == topics.TOPIC_METRICS]
        assert metrics and all("always" in m["diagnostics"] and "never" not in m["diagnostics"] for m in metrics)
        assert {m["speed_cmd_kn"] for m in metrics} == {None, 12.5}
        assert ("partly" in metrics[0]["diagnostics"]) is (layout == "every-step")


def test_a_changed_metric_is_a_difference(tmp_path, monkeypatch):
    """One metric one ulp off, at one step: the decoded dicts differ there (the comparison is
    not blind to the values)."""
    from harness.storage import mcap_writer

    traj = fake_trajectory(1, n_steps=25)
    _, per_target = fake_encounters(traj)
    cpa = fake_cpa(traj)
    kwargs = dict(tcpa_min=cpa["tcpa_min"][0], dcpa_nm=cpa["dcpa_nm"][0], target_encounters=list(per_target[0]))
    ref = _content(write_run_mcap(tmp_path / "ref.mcap", traj, 0, reference=True, **kwargs))[0]
    original = mcap_writer._metrics_messages

    def off_by_an_ulp(traj, group, modes):
        import dataclasses

        heading = group.heading.copy()
        heading[7] = np.nextafter(heading[7], np.inf)
        return original(traj, dataclasses.replace(group, arrays={**group.arrays, "heading": heading}), modes)

    monkeypatch.setattr(mcap_writer, "_metrics_messages", off_by_an_ulp)
    fast = _content(write_run_mcap(tmp_path / "fast.mcap", traj, 0, **kwargs))[0]
    differ = [i for i, (a, b) in enumerate(zip(fast, ref)) if a != b]
    assert len(differ) == 1 and fast[differ[0]][0] == topics.TOPIC_METRICS
    assert fast[differ[0]][-1]["heading_deg"] == np.nextafter(ref[differ[0]][-1]["heading_deg"], np.inf)


def test_wire_encoding_equals_the_sdk_encoder():
    rng = np.random.default_rng(3)
    x = rng.normal(size=200) * 10.0 ** rng.integers(-3, 9, size=200)
    x[::7], x[3::11], x[5] = 0.0, -0.0, np.nan     # zeros are left out, NaN is not
    y = np.roll(x, 3)
    sec, nsec = rng.integers(0, 10 ** 6, size=200), rng.integers(0, 10 ** 9, size=200)
    sec[::5] = 0
    rows = pb.concat(pb.message(6, pb.concat(pb.uint(1, sec), pb.uint(2, nsec))), pb.string(7, "own_ship", 200),
                     pb.double(1, x), pb.double(2, y))
    labels = ["a" * int(k) for k in rng.integers(0, 300, size=200)]
    texts = pb.concat(pb.flag(2, True, 200), pb.string(6, labels))
    for i, (got, text) in enumerate(zip(rows.tolist(), texts.tolist())):
        ts = fm.Timestamp(sec=int(sec[i]), nsec=int(nsec[i]))
        want = fm.LocationFix(timestamp=ts, frame_id="own_ship", latitude=float(x[i]), longitude=float(y[i]))
        # fields in number order: latitude (1), longitude (2) before timestamp (6), frame_id (7)
        assert _reordered(got) == want.encode()
        assert text == fm.TextPrimitive(billboard=True, text=labels[i]).encode()


def _reordered(b: bytes) -> bytes:
    """Our LocationFix rows are written timestamp first: put the fields in number order."""
    fields, i = [], 0
    while i < len(b):
        key = b[i]
        field, wire = key >> 3, key & 7
        j = i + 1
        if wire == 1:
            j += 8
        elif wire == 2:
            n, shift = 0, 0
            while True:
                n |= (b[j] & 0x7F) << shift
                shift += 7
                j += 1
                if b[j - 1] < 0x80:
                    break
            j += n
        fields.append((field, b[i:j]))
        i = j
    return b"".join(f for _, f in sorted(fields, key=lambda t: t[0]))


def test_rows_operations():
    a = pb.from_bytes([b"ab", b"", b"cde"])
    b = pb.from_bytes([b"1", b"22", b""])
    assert pb.concat(a, b).tolist() == [b"ab1", b"22", b"cde"]
    assert pb.take(a, [2, 0, 2]).tolist() == [b"cde", b"ab", b"cde"]
    assert pb.keep(a, [False, True, True]).tolist() == [b"", b"", b"cde"]
    assert pb.group(pb.concat(a, b), [2, 1]).tolist() == [b"ab122", b"cde"]
    assert pb.varints(np.array([0, 1, 127, 128, 300, 2 ** 40])).tolist() == [
        b"\x00", b"\x01", b"\x7f", b"\x80\x01", b"\xac\x02", bytes([0x80, 0x80, 0x80, 0x80, 0x80, 0x20])]
    with pytest.raises(ValueError):
        pb.varints(np.array([-1]))
