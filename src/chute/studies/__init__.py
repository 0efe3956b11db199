"""Studies built on the IPM solvers: design sweeps (:mod:`chute.studies.sweep`) and scaling."""
