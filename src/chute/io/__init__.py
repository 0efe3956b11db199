"""File input and output: riser-load CSV, FlySight logs, catalogs, sweep outputs."""
