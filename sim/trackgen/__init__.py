"""Procedural tracks: a control polygon with rounded corners, rasterised and written as PNG + JSON.

One module per step, in the order a track is made:

* ``spec``: ``TrackSpec``, the parameters of one track, and how they are read from JSON;
* ``geometry``: control polygon, rounded corners, centre line, clearance;
* ``measure``: the study's five map aspects, measured from the centre line and the walls;
* ``draw``: painting the image, atomic PNG writes, the preview grid;
* ``build``: ``generate_track`` puts them together (layout, image, JSON document);
* ``width``: the road width along the lap (narrowing sections);
* ``specs``: the specs of the six bundled maps;
* ``challenge``: the challenge set, a family of random tracks with hairpins and chicanes;
* ``aspects``: the aspects set, tracks that vary one of the five aspects at a time;
* ``cli``: ``python -m sim.trackgen --all | --challenge | --aspects | --spec FILE --out DIR``.

Implements: the study, "Maps" (tracks varied by total distance, straight sections, turn
sections, turn sharpness and track width) and "Simulator" (image tracks with a start and
checkpoints).
"""

from sim.trackgen.aspects import aspect_specs, aspect_tracks
from sim.trackgen.build import GeneratedTrack, generate_track, write_preview, write_track
from sim.trackgen.challenge import FAMILY, TEST_SEEDS, TRAIN_SEEDS, ChallengeFamily, challenge_specs
from sim.trackgen.cli import main, regenerate_aspects, regenerate_bundled, regenerate_challenge
from sim.trackgen.spec import TrackSpec, TrackSpecError, load_spec, spec_from_dict
from sim.trackgen.specs import BUNDLED_SPECS

__all__ = [
    "BUNDLED_SPECS",
    "FAMILY",
    "TEST_SEEDS",
    "TRAIN_SEEDS",
    "ChallengeFamily",
    "GeneratedTrack",
    "TrackSpec",
    "TrackSpecError",
    "aspect_specs",
    "aspect_tracks",
    "challenge_specs",
    "generate_track",
    "load_spec",
    "main",
    "regenerate_aspects",
    "regenerate_bundled",
    "regenerate_challenge",
    "spec_from_dict",
    "write_preview",
    "write_track",
]
