"""Classical opening-load methods and human-factors metrics (pure functions on SI floats).

- :mod:`chute.methods.pflanz`: Pflanz's opening-load factor X1 from the mass ratio A.
- :mod:`chute.methods.knacke`: Knacke's F = C_x X1 q_s (CdS)_0, his C_x and fill-constant tables.
- :mod:`chute.methods.power_law`: the power-law drag-area growth solved with gravity (ODE).
- :mod:`chute.methods.human`: peak g, time above 3/5 g, onset rate, DRI, opening time, altitude
  loss for any deceleration history.

Sources and assumptions are in each module's docstrings and in docs/methods.md.
"""
