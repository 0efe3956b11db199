"""chute.core.kernels."""
