"""Analysis of measured jumps: stage detection and model fitting."""
