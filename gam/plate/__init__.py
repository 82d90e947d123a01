"""Kirchhoff plate bending of a rectangle under uniform load (thesis §3.4–3.5).

Public API
----------
Plate, PlateSolution           the problem (SI) and a solved field set (model.py)
levy, navier                   analytic series (series.py)
fem, structured_mesh           Argyris finite elements (fem.py)
refinement_study, RefinementStudy   singularity detection (singular.py)
analyse, grasp_plate, shear_table, edge_midpoint_shear, mesh_size_for   (analysis.py)
E_SILICON, STRENGTH_SILICON    material constants with their sources
"""

from .analysis import (GRASPS, READINGS, SUMMARY_KEYS, analyse, choose_method,
                       edge_midpoint_shear, grasp_plate, mesh_size_for, shear_table)
from .fem import fem, structured_mesh
from .model import E_SILICON, FIELDS, STRENGTH_SILICON, Plate, PlateSolution
from .series import levy, navier
from .singular import RATE_SINGULAR, RefinementStudy, refinement_study

__all__ = ["GRASPS", "READINGS", "SUMMARY_KEYS", "analyse", "choose_method",
           "edge_midpoint_shear", "grasp_plate", "mesh_size_for", "shear_table", "fem",
           "structured_mesh", "E_SILICON", "FIELDS", "STRENGTH_SILICON", "Plate",
           "PlateSolution", "levy", "navier", "RATE_SINGULAR", "RefinementStudy",
           "refinement_study"]
