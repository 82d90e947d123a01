"""Chapter 4 trial data: schemas and loaders (schemas), the seeded reconstruction of the CSVs
from the thesis' summaries (reconstruct), statistics (stats), where a notebook's data come from
and how they are labelled (provenance), and the tables and sentences of notebooks 04 and 05
(gam.reports.pull, gam.reports.placement). The pull-test resistance LP lives in gam.gws.resistance."""
