"""Chapter 4 trial data: schemas and loaders, the seeded reconstruction of the CSVs from the
thesis' summaries, statistics, and the pull-test resistance linear program."""

#: The compendium's gripper names, in its display order (configs, CSVs, ledger ids, CLI
#: choices). Defined here, free of imports, so that light modules (the CLI parsers) can use it.
GRIPPERS = ("surface", "three_point", "four_point")
