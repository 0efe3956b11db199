"""chute.studies.dispersion.run."""
