"""Model calibration from rig logs: log format, parameter fit, plant files (docs/calibration.md)."""

__all__ = []
