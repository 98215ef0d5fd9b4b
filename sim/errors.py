"""Named errors of the simulator: each says which file or argument is wrong and why."""


class TrackError(ValueError):
    """A track's image or JSON sidecar is missing, unreadable or inconsistent."""


class ActionError(ValueError):
    """An action outside the environment's action set."""
