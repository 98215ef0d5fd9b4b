"""The aspects track set: one aspect moved at a time, the other four held, files the family
remakes byte for byte, and tracks that pass every check."""

import json
from functools import cache

import numpy as np
import pytest

import sim
from sim.car import CarParams
from sim.track import ASPECT_KEYS, resolve_track_json
from sim.trackgen import main
from sim.trackgen.aspects import (
    BASE,
    LEVELS,
    VARIATIONS,
    Design,
    aspect_designs,
    aspect_spec,
    aspect_track,
    control_points,
)
from sim.trackgen.measure import centreline_aspects, measure_width
from sim.trackgen.spec import TrackSpecError

NAMES = ["asp_base"] + [f"asp_{a}_{lv}" for a in ASPECT_KEYS for lv in ("low", "high")]
HELD_TOLERANCE = {  # how far a held aspect may stray from the base's value
    "total_distance": 0.01,  # relative
    "straight_sections": 0,  # counts: exactly
    "turn_sections": 0,
    "turn_sharpness": 0.02,  # relative
    "track_width": 2.0,  # px
}


@cache
def loaded(name):
    return sim.load_track(name)


def measured(name):
    """The aspects the simulator reports for a track (``Track.aspects``: measured by the
    generator on its 2 px centre line and painted walls)."""
    return loaded(name).aspects


@cache
def remeasured(name):
    """The five aspects measured again from the loaded track's sidecar centre line (every
    10 px, rounded to 0.1 px) and its wall mask."""
    track = loaded(name)
    centre = np.asarray(track.centre_line, dtype=float)
    return {**centreline_aspects(centre), "track_width": measure_width(track.wall, centre)}


def sidecar(name):
    return json.loads(resolve_track_json(name).read_text())


def within(aspect, value, base):
    tolerance = HELD_TOLERANCE[aspect]
    if aspect in ("total_distance", "turn_sharpness"):
        return abs(value - base) <= tolerance * base
    return abs(value - base) <= tolerance


@pytest.mark.slow
def test_the_set_is_named_and_listed_base_first():
    assert "aspects" in sim.TRACK_SETS and "aspects" in sim.track_sets()
    assert sim.list_tracks("aspects") == NAMES
    assert loaded("asp_base").json_path.parent.name == "aspects"
    assert not set(NAMES) & (set(sim.list_tracks()) | set(sim.list_tracks("challenge")))


@pytest.mark.parametrize("aspect", ASPECT_KEYS)
@pytest.mark.slow
def test_the_varied_aspect_moves_low_to_high_and_the_others_stay_at_the_base(aspect):
    low, base, high = (measured(f"asp_{aspect}_low"), measured("asp_base"),
                       measured(f"asp_{aspect}_high"))  # fmt: skip
    assert low[aspect] < base[aspect] < high[aspect]
    spread = (high[aspect] - low[aspect]) / base[aspect]
    assert spread >= 0.5  # a real move, not measurement noise
    for other in ASPECT_KEYS:
        if other != aspect:
            for level in (low, high):
                assert within(other, level[other], base[other]), (aspect, other, level[other])


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.slow
def test_the_json_states_the_family_the_varied_aspect_and_the_measured_aspects(name):
    doc = sidecar(name)
    family = doc["generator"]["family"]
    assert family["name"] == "aspects"
    if name == "asp_base":
        assert family["varied"] is None and family["level"] == "mid"
    else:
        aspect, level = name.removeprefix("asp_").rsplit("_", 1)
        assert (family["varied"], family["level"]) == (aspect, level)
        assert family["value"] == family["design"][aspect]
    assert doc["aspects"] == measured(name)
    again = remeasured(name)  # the coarser sidecar line: its rounding makes turns a bit sharper
    for key in ASPECT_KEYS:
        assert within(key, doc["aspects"][key], family["design"][key]), key
        assert again[key] == pytest.approx(doc["aspects"][key], rel=0.05 if key == "turn_sharpness"
                                           else 1e-3, abs=0.5), key  # fmt: skip


def test_committed_specs_are_what_the_designs_give():
    for row, name in zip(aspect_designs(), NAMES, strict=True):
        spec = aspect_spec(*row)
        assert spec.name == name
        assert sidecar(name)["generator"]["spec"] == json.loads(json.dumps(spec.to_dict()))


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_every_aspects_track_passes_every_check(name):
    from sim.trackcheck import check_track

    assert check_track(loaded(name), CarParams(crash_test="corners")) == []
    assert check_track(loaded(name), CarParams(crash_test="swept")) == []


def test_each_variation_changes_one_design_value_from_the_base():
    base = BASE.expected()
    for aspect, levels in VARIATIONS.items():
        assert set(levels) == set(LEVELS)
        for design in levels.values():
            changed = [k for k, v in design.expected().items() if v != base[k]]
            assert changed == [aspect]


def test_the_control_polygon_closes_and_its_start_edge_heads_east():
    points = control_points(BASE.half_lap(), BASE.radius)
    edges = np.roll(points, -1, axis=0) - points
    assert np.allclose(edges.sum(axis=0), 0.0)
    assert edges[0][1] == pytest.approx(0.0) and edges[0][0] > 0


def test_a_distance_too_short_for_the_turns_is_refused_naming_the_straights():
    with pytest.raises(TrackSpecError, match=r"start straight of -?\d+ px \(needs >= 300\)"):
        Design(distance=2500.0).half_lap()


@pytest.mark.slow
def test_the_command_writes_the_set_byte_for_byte_and_its_preview(tmp_path, monkeypatch, capsys):
    """``--aspects`` writes every track of the set plus the preview: here two of them, the base
    and turn sharpness high (rows 0 and 8), whose files must equal the committed ones byte
    for byte; the spec test above covers the other rows, drawn by the same code."""
    import sim.trackgen.cli as cli

    rows = [aspect_designs()[row] for row in (0, 8)]
    monkeypatch.setattr(cli, "aspect_tracks", lambda: [aspect_track(*row) for row in rows])
    assert main(["--aspects", "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [
        "asp_base.json",
        "asp_base.png",
        "asp_turn_sharpness_high.json",
        "asp_turn_sharpness_high.png",
        "preview.png",
    ]
    assert str(tmp_path / "preview.png") in capsys.readouterr().out
    for name in ("asp_base", "asp_turn_sharpness_high"):
        committed = resolve_track_json(name)
        assert (tmp_path / f"{name}.json").read_bytes() == committed.read_bytes(), name
        png = committed.with_suffix(".png")
        assert (tmp_path / f"{name}.png").read_bytes() == png.read_bytes(), name
