"""Holdframe: slow-in and slow-out for sketched motion with the animation bilateral filter."""

__version__ = "0.1.0"
