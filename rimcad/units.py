"""The one length conversion: the parameters, the skeleton and the CAD work in millimetres (the
unit is in every name, ``*_mm``); glTF, MuJoCo and the mechanics' formulas work in metres."""

M_PER_MM = 1e-3
