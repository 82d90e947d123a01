"""What the notebooks say, computed from their runs: one report module per notebook family.

Reports sit on top of the domains and plotting: they load a run's designs
(:mod:`~gam.reports.designs`), call the domains, hand the results to :mod:`gam.plotting`, and
build the ledger rows and the Markdown sentences that state numbers or findings, so a notebook
says only what its run found.

- :mod:`~gam.reports.designs` — the grasp files of a run, and whether they are the thesis';
- :mod:`~gam.reports.gws` — notebooks 01–02 (Chapter 3, wrench spaces, Table 3.2, Table 4.1 ε);
- :mod:`~gam.reports.plate` — notebook 03 (§3.4–3.5 plate shear);
- :mod:`~gam.reports.pull` — notebook 04 (§4.1 pull tests);
- :mod:`~gam.reports.placement` — notebook 05 (§4.2 placement trials);
- :mod:`~gam.reports.emulator` — notebook 06 (Appendix A.3 on the machine emulator);
- :mod:`~gam.reports.design` — notebook 07 (design search).
"""
