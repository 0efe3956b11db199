"""chute.core.opening.solve."""
