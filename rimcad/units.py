"""The one length conversion: the parameters, the skeleton and the CAD work in millimetres (the
unit is in every name, ``*_mm``); glTF, MuJoCo and the mechanics' formulas work in metres."""

M_PER_MM = 1e-3
MM_PER_M = 1e3  # (its inverse exactly: x * 1e3, not x / 1e-3, which can differ in the last bit)


def metres(values_mm):
    """mm → m, as floats (an array for a sequence)."""
    import numpy as np  # (here: the no-op build imports this module before numpy is needed)

    return np.asarray(values_mm, dtype=float) * M_PER_MM


def millimetres(values_m):
    """m → mm, as floats (an array for a sequence)."""
    import numpy as np

    return np.asarray(values_m, dtype=float) * MM_PER_M
