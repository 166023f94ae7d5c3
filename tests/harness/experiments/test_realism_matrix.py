"""The realism matrix's variants come from the packaged generation profile, one factor each."""

from harness.experiments.realism_matrix import variants


def test_each_variant_switches_on_its_factors_only():
    v = variants()
    assert list(v) == ["none", "current", "sensor noise", "current + sensor noise", "reactive"]
    assert v["none"] is None
    reactive = v["reactive"]
    # Every moving target navigates, with own ship's navigator (None: the "own-ship" marker).
    assert reactive.reactive.probability == 1.0 and reactive.reactive.navigator is None
    assert (reactive.current, reactive.sensors, reactive.ship_size, reactive.wind_drift) == (None,) * 4
    assert v["current"].reactive is None and v["current + sensor noise"].reactive is None
