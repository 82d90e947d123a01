"""Kirchhoff plate bending of a rectangle under uniform load (thesis §3.4–3.5).

Public API
----------
Plate, PlateSolution           the problem (SI) and a solved field set (model.py)
levy, navier                   analytic series (series.py)
fem, structured_mesh           Argyris finite elements (fem.py)
refinement_study, RefinementStudy   singularity detection (singular.py)
plate_maxima, dimensional, shear_table, edge_midpoint_shear, mesh_size_for   (analysis.py)
supports_for_grasp, plate_for_grasp, grasp_plate   the plate model of a grasp file (grasps.py)
finite_shear                   the finite shear designs are compared by (analysis.py)
E_SILICON, STRENGTH_SILICON    material constants with their sources
"""

from .analysis import (
                       ROUND_OFF,
                       SUMMARY_KEYS,
                       choose_method,
                       dimensional,
                       edge_midpoint_shear,
                       finite_shear,
                       mesh_size_for,
                       plate_maxima,
                       round_off,
                       shear_table,
)
from .fem import fem, structured_mesh
from .grasps import (
    GRASPS,
    READINGS,
    THESIS_READINGS,
    Supports,
    grasp_plate,
    plate_for_grasp,
    supports_for_grasp,
)
from .model import E_SILICON, FIELDS, STRENGTH_SILICON, Plate, PlateSolution
from .series import levy, navier
from .singular import RATE_SINGULAR, RefinementStudy, refinement_study

__all__ = ["GRASPS", "READINGS", "ROUND_OFF", "SUMMARY_KEYS", "choose_method", "dimensional",
           "edge_midpoint_shear", "finite_shear", "mesh_size_for", "plate_maxima", "round_off", "shear_table",
           "fem", "structured_mesh", "grasp_plate", "supports_for_grasp", "plate_for_grasp",
           "Supports", "THESIS_READINGS",
           "E_SILICON", "FIELDS", "STRENGTH_SILICON", "Plate", "PlateSolution", "levy", "navier",
           "RATE_SINGULAR", "RefinementStudy", "refinement_study"]
