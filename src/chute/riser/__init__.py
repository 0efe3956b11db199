"""chute.riser."""
