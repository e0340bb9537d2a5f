"""rimcad: a parametric CAD and fabrication generator for the RIM Hand."""

__version__ = "0.1.0"
