"""Meshes: welding tessellations, validity, open channels, interference. No CAD kernel here."""
