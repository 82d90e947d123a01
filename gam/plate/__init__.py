"""Kirchhoff plate bending of a rectangle (thesis §3.4–3.5)."""
from .model import E_SILICON, FIELDS, STRENGTH_SILICON, Plate, PlateSolution
from .series import levy, navier
from .fem import fem, structured_mesh
