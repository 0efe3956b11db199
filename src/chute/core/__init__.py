"""Numeric core of chute: pure functions on SI floats and arrays.

Import contract: nothing under ``chute.core`` imports a units library or a plotting library;
units are attached at the edges (``chute.units``, ``chute.api``, the command line, ``chute.io``).
"""
