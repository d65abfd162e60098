"""Conversion between ROS messages and plain Python values; nothing else."""

__all__: list[str] = []
