"""Physical constants used by the core [SI]."""

#: Standard acceleration of gravity [m/s^2] (CGPM 1901, exact). Used to convert between weight
#: and mass when only one is given, and to express accelerations in g.
G0 = 9.80665
