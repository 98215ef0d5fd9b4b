import dataclasses
import json

import numpy as np
import pytest

import sim
from sim.track import load_wall_mask


def _rewrite(path, **changes):
    data = json.loads(path.read_text())
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    path.write_text(json.dumps(data))
    return path


def test_load_track_reads_fields_and_wall_mask(oval):
    assert oval.name == "oval"
    assert (oval.width, oval.height) == (480, 320)
    assert oval.start.angle == 0 and len(oval.checkpoints) == 3
    # the island in the middle and the outer border are wall, the road is not
    assert oval.is_wall(240, 160) and oval.is_wall(5, 5)
    assert not oval.is_wall(240, 230)
    assert oval.is_wall(-1, 10) and oval.is_wall(10, 320)  # off the map counts as wall


def test_unknown_name_lists_bundled_tracks():
    with pytest.raises(sim.TrackError, match="unknown track 'nope'; bundled tracks"):
        sim.load_track("nope")


def test_missing_json_file_is_named(tmp_path):
    with pytest.raises(sim.TrackError, match="does not exist"):
        sim.load_track(tmp_path / "absent.json")


def test_a_symlink_loop_is_named_as_one(tmp_path):
    (tmp_path / "a.json").symlink_to(tmp_path / "b.json")
    (tmp_path / "b.json").symlink_to(tmp_path / "a.json")
    with pytest.raises(sim.TrackError, match=r"a\.json is a symbolic link that leads nowhere"):
        sim.load_track(tmp_path / "a.json")


def test_invalid_json_names_the_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(sim.TrackError, match="bad.json: not valid JSON"):
        sim.load_track(bad)


@pytest.mark.parametrize("reader", ["track", "spec"])
def test_the_json_files_of_sim_are_read_with_one_rule(tmp_path, reader):
    """A track sidecar and a track spec are read by ``sim.fileio.read_json``: the same errors
    (their own classes), naming the file and what is wrong with it."""
    from sim.trackgen.spec import TrackSpecError, load_spec

    load, error, what = {
        "track": (sim.load_track, sim.TrackError, "track file"),
        "spec": (load_spec, TrackSpecError, "track spec"),
    }[reader]
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x",\n "width": }', encoding="utf-8")
    with pytest.raises(error, match=r"bad\.json: not valid JSON: .*line 2 column 11"):
        load(bad)
    bad.write_bytes(b'{"name": "\xff"}')
    with pytest.raises(error, match=rf"bad\.json: cannot read {what}: .*utf-8"):
        load(bad)


def test_only_sim_fileio_parses_json():
    """``read_json`` is the simulator's one JSON reader: no other module of ``sim`` parses a
    JSON file with its own error handling."""
    import ast
    from pathlib import Path

    root = Path(sim.__file__).parent
    parsing = [
        f"{path.relative_to(root)}:{node.lineno}"
        for path in root.rglob("*.py")
        if path.name != "fileio.py"
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
        if isinstance(node, ast.Attribute) and node.attr in ("load", "loads")
        and isinstance(node.value, ast.Name) and node.value.id == "json"
    ]  # fmt: skip
    assert parsing == []


def test_missing_field(oval_path):
    _rewrite(oval_path, checkpoints=None)
    with pytest.raises(sim.TrackError, match=r"missing field\(s\) \['checkpoints'\]"):
        sim.load_track(oval_path)


def test_unknown_field(oval_path):
    _rewrite(oval_path, colour="red")
    with pytest.raises(sim.TrackError, match=r"unknown field\(s\) \['colour'\]"):
        sim.load_track(oval_path)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"start": {"x": 240, "y": 230, "angle": 10}}, "start.angle"),
        ({"start": {"x": "a", "y": 230, "angle": 0}}, "start.x"),
        ({"checkpoints": [{"x": 1, "y": 2}]}, r"checkpoints\[0\]"),
        ({"checkpoints": [{"x": 240, "y": 230, "radius": -1}]}, "radius"),
        ({"wall_color": [255, 255]}, "wall_color"),
        ({"finish_line": [[0, 0]]}, "finish_line"),
        ({"aspects": {"track_width": 3}}, "aspects"),
        ({"name": 5}, "name: must be a non-empty string"),
    ],
)
def test_mistyped_fields_are_named(oval_path, changes, message):
    _rewrite(oval_path, **changes)
    with pytest.raises(sim.TrackError, match=message):
        sim.load_track(oval_path)


def test_start_on_a_wall_is_rejected(oval_path):
    _rewrite(oval_path, start={"x": 240, "y": 160, "angle": 0})
    with pytest.raises(sim.TrackError, match="start pose .* is on a wall"):
        sim.load_track(oval_path)


def test_checkpoint_on_a_wall_is_rejected(oval_path):
    _rewrite(oval_path, checkpoints=[{"x": 5, "y": 5, "radius": 10}])
    with pytest.raises(sim.TrackError, match="checkpoint 0 centre"):
        sim.load_track(oval_path)


def test_missing_or_unreadable_image(oval_path, tmp_path):
    png = (tmp_path / "oval.png").read_bytes()
    (tmp_path / "oval.png").write_bytes(b"this is not a png")
    with pytest.raises(sim.TrackError, match="must be a PNG .*, but its content is not a PNG"):
        sim.load_track(oval_path)
    (tmp_path / "oval.png").write_bytes(png[:60])  # a PNG cut short
    with pytest.raises(sim.TrackError, match="cannot read image"):
        sim.load_track(oval_path)
    (tmp_path / "oval.png").unlink()
    with pytest.raises(sim.TrackError, match="image .* does not exist"):
        sim.load_track(oval_path)


def test_wall_mask_matches_colour_exactly(oval):
    mask = load_wall_mask(oval.image_path, (255, 255, 255), oval.image_path)
    assert mask.shape == (320, 480) and mask.dtype == bool
    assert (mask == oval.wall).all()
    grey = load_wall_mask(oval.image_path, (90, 90, 90), oval.image_path)
    assert not (grey & mask).any() and grey[230, 240]


def test_wall_mask_needs_all_three_channels_to_match(tmp_path):
    """Pixels that match the wall colour in one or two channels only are road: the mask is
    exactly "every channel equal", pixel for pixel, on a noisy image of near-wall colours."""
    import pygame

    rng = np.random.default_rng(2)
    colour = np.array([200, 10, 90])
    pixels = colour + rng.integers(0, 2, size=(64, 48, 3))  # (width, height, 3), pygame's order
    path = tmp_path / "noise.png"
    pygame.image.save(pygame.surfarray.make_surface(pixels.astype(np.uint8)), str(path))
    mask = load_wall_mask(path, tuple(int(c) for c in colour), path)
    expected = np.all(pixels == colour, axis=2).T
    assert mask.shape == (48, 64) and mask.flags.c_contiguous
    assert np.array_equal(mask, expected) and 0 < mask.sum() < mask.size / 4


@pytest.mark.slow  # builds two courses
def test_start_pose_too_close_to_the_edge_is_rejected_by_envs(oval_path, oval):
    # centre on the road (y = 270) but the 40 px car's corners reach the wall at row 280
    _rewrite(oval_path, start={"x": 240, "y": 270, "angle": 0})
    with pytest.raises(sim.TrackError, match="start: .* corner of the 40 px car is on a wall"):
        sim.load_track(oval_path)
    track = dataclasses.replace(oval, start=sim.Pose(240, 270, 0))  # built in memory: unchecked
    with pytest.raises(sim.TrackError, match="the 40 px car touches a wall"):
        sim.RaceEnv(track)
    with pytest.raises(sim.TrackError, match="touches a wall"):
        sim.BatchRace(track, 2)


def test_an_image_that_is_not_really_a_png_is_refused_naming_its_format(tmp_path, oval_path):
    """A JPEG renamed .png used to load, its compression turning a quarter of the wall
    pixels into near-white road; an SVG renamed .png was rasterised. Both are refused."""
    import pygame

    image = oval_path.parent / "oval.png"
    pygame.image.save(pygame.image.load(str(image)), str(tmp_path / "real.jpg"))
    image.write_bytes((tmp_path / "real.jpg").read_bytes())
    with pytest.raises(
        sim.TrackError, match=r"must be a PNG \(lossless\), but its content is a JP"
    ):
        sim.load_track(oval_path)
    image.write_bytes(b'<svg xmlns="http://www.w3.org/2000/svg" width="20000" height="20000"/>')
    with pytest.raises(sim.TrackError, match="content is a SVG file"):
        sim.load_track(oval_path)


def test_an_image_above_the_pixel_limit_is_refused_before_decoding(oval_path, monkeypatch):
    """The size comes from the PNG header: a 20000 x 20000 image is refused at once (it took
    117 s and 4 GB before a MemoryError); the limit can be raised."""
    import struct
    import zlib

    image = oval_path.parent / "oval.png"
    ihdr = struct.pack(">IIBBBBB", 20000, 20000, 8, 2, 0, 0, 0)
    chunk = struct.pack(">I", len(ihdr)) + b"IHDR" + ihdr
    chunk += struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    original = image.read_bytes()
    image.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk)  # a header, no pixel data
    with pytest.raises(sim.TrackError, match=r"20000 x 20000 = 400,000,000 pixels, more than"):
        sim.load_track(oval_path)
    image.write_bytes(original)
    monkeypatch.setenv("NEATQ_MAX_IMAGE_PIXELS", "1000")
    with pytest.raises(sim.TrackError, match="NEATQ_MAX_IMAGE_PIXELS"):
        sim.load_track(oval_path)
    monkeypatch.setenv("NEATQ_MAX_IMAGE_PIXELS", str(480 * 320))
    assert sim.load_track(oval_path).width == 480


def test_a_number_beyond_float_range_is_a_named_problem(oval_path):
    import json

    data = json.loads(oval_path.read_text())
    data["start"]["x"] = 10**400
    oval_path.write_text(json.dumps(data))
    with pytest.raises(sim.TrackError, match=r"start.x.*must be a finite number, got 1000000"):
        sim.load_track(oval_path)


def test_batch_race_step_before_reset_names_the_mistake(oval):
    env = sim.BatchRace(oval, 3)
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step"):
        env.step(np.zeros(3, dtype=int))
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step"):
        env.step_running(np.zeros(3, dtype=int))
