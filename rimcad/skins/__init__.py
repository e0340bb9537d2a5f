"""The silicone skins' geometry, as data: each finger's and the thumb's sleeve (``sleeve``) and
the palm's pad with its air pocket (``palm``), laid out from the skeleton, and a hand measured
over them as a person's is (``measure``). Pure numpy, beside
the skeleton and below everything that uses them: sizing and the model's test objects measure a
hand over its sleeves, the CAD writes their solids, the molds cast them, the model presses on them.
"""
