"""Chapter 4 trial data: schemas and loaders, the seeded reconstruction of the CSVs from the
thesis' summaries, and statistics. (The pull-test resistance LP lives in gam.gws.resistance.)"""
