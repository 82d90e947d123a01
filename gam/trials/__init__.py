"""Chapter 4 trial data: schemas and loaders, the seeded reconstruction of the CSVs from the
thesis' summaries, statistics, and the pull-test resistance linear program."""
