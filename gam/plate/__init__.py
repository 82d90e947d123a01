"""Kirchhoff plate bending of a rectangle under uniform load (thesis §3.4–3.5).

Public API
----------
Plate, PlateSolution           the problem (SI) and a solved field set (model.py)
levy, navier                   analytic series (series.py)
fem, structured_mesh           Argyris finite elements (fem.py)
refinement_study, RefinementStudy   singularity detection (singular.py)
plate_maxima, dimensional, shear_table, edge_midpoint_shear, mesh_size_for   (analysis.py)
grasp_plate, plate_for_grasp, grasp_supports   Table 3.3's plate models of grasps (grasps.py)
E_SILICON, STRENGTH_SILICON    material constants with their sources
"""

from .analysis import (
                       ROUND_OFF,
                       SUMMARY_KEYS,
                       choose_method,
                       dimensional,
                       edge_midpoint_shear,
                       mesh_size_for,
                       plate_maxima,
                       round_off,
                       shear_table,
)
from .fem import fem, structured_mesh
from .grasps import GRASPS, READINGS, grasp_plate, grasp_supports, plate_for_grasp
from .model import E_SILICON, FIELDS, STRENGTH_SILICON, Plate, PlateSolution
from .series import levy, navier
from .singular import RATE_SINGULAR, RefinementStudy, refinement_study

__all__ = ["GRASPS", "READINGS", "ROUND_OFF", "SUMMARY_KEYS", "choose_method", "dimensional",
           "edge_midpoint_shear", "mesh_size_for", "plate_maxima", "round_off", "shear_table",
           "fem", "structured_mesh", "grasp_plate", "grasp_supports", "plate_for_grasp",
           "E_SILICON", "FIELDS", "STRENGTH_SILICON", "Plate", "PlateSolution", "levy", "navier",
           "RATE_SINGULAR", "RefinementStudy", "refinement_study"]
