"""chute.flysight."""
