"""Track maps bundled with the project: PNG images with JSON sidecars (see README.md here)."""

from pathlib import Path

MAPS_DIR = Path(__file__).resolve().parent
