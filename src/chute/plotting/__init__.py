"""Plots: functions that take and return matplotlib Axes (matplotlib is imported here only)."""
