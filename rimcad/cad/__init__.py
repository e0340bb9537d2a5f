"""The only package that imports the CAD kernel (CadQuery/OCP).

Everything here draws what :mod:`rimcad.skeleton` describes; no dimension is invented here.
"""
