"""The silicone skins' geometry, as data: each finger's and the thumb's sleeve (``sleeve``) and
the palm's pad with its air pocket (``palm``), laid out from the skeleton. Pure numpy, beside
the skeleton and below everything that uses them: sizing measures a hand over its sleeves, the
CAD writes their solids, the molds cast them, the model presses on them.
"""
