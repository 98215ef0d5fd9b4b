"""The specs of the six bundled maps (``python -m sim.trackgen --all`` rebuilds them).

The first four are the study's maps, described there only in words ("simple loop", "loop with
curves", "slight sharp turns", "constant turns and twists"); the last two vary the aspects the
study's four keep fixed: track width and total distance with long straights.

Implements: the study, "Maps" (four maps of growing difficulty), plus two maps of our own.
"""

from __future__ import annotations

from sim.trackgen.spec import TrackSpec

MAP1_LOOP = TrackSpec(
    name="map1_loop",
    description="The study's map 1: a simple loop of long straights and wide turns.",
    points=((330, 920), (1560, 920), (1760, 640), (1640, 200), (720, 160), (180, 420)),
    corner_radius=240,
    start_edge=0,
    n_checkpoints=9,
)

MAP2_CURVES = TrackSpec(
    name="map2_curves",
    description="The study's map 2: a loop with curves, including an S-bend.",
    seed=0,
    n_points=9,
    radial_jitter=0.3,
    angle_jitter=0.4,
    corner_radius=350,
    n_checkpoints=10,
)

MAP3_SHARP = TrackSpec(
    name="map3_sharp",
    description="The study's map 3: straights joined by slightly sharp turns (arcs of 95 px).",
    seed=9,
    n_points=7,
    radial_jitter=0.35,
    angle_jitter=0.5,
    corner_radius=95,
    n_checkpoints=10,
)

MAP4_TWISTS = TrackSpec(
    name="map4_twists",
    description="The study's map 4: constant turns and twists, one bend running into the next.",
    points=(
        (560, 950),
        (1000, 950),
        (1300, 760),
        (1560, 950),
        (1790, 700),
        (1560, 480),
        (1790, 250),
        (1500, 130),
        (1250, 420),
        (1000, 130),
        (720, 420),
        (470, 130),
        (130, 250),
        (380, 560),
        (130, 800),
        (300, 950),
    ),
    corner_radius=400,
    start_edge=0,
    n_checkpoints=12,
)

MAP5_NARROW = TrackSpec(
    name="map5_narrow",
    description="A narrow track (90 px road) with curves and kinks: little room for error.",
    seed=0,
    n_points=12,
    radial_jitter=0.25,
    angle_jitter=0.4,
    wave=0.25,
    corner_radius=300,
    width=90,
    n_checkpoints=10,
)

MAP6_LONG = TrackSpec(
    name="map6_long",
    description="A long track with long straights, folded into the image by two hairpins.",
    points=(
        (140, 945),
        (1780, 945),
        (1780, 135),
        (140, 135),
        (140, 405),
        (1380, 405),
        (1380, 675),
        (140, 675),
    ),
    corner_radius=250,
    start_edge=0,
    n_checkpoints=16,
)

BUNDLED_SPECS = (MAP1_LOOP, MAP2_CURVES, MAP3_SHARP, MAP4_TWISTS, MAP5_NARROW, MAP6_LONG)
