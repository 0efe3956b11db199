"""chute.flysight.synth."""
