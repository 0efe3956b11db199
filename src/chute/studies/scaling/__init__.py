"""chute.studies.scaling."""
