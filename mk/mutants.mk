# Mutation testing of the numeric core with mutmut 3 (configuration: [tool.mutmut] in
# pyproject.toml). Slow — most of an hour on two cores — so it is not part of `make test` or CI.
# mutmut works in mutants/ (a mutated copy of gam/ and tests/) and resumes where it stopped;
# `make mutants MUTANTS='gam.ledger.*'` restricts the run to mutants whose names match.
.PHONY: mutants
MUTANTS ?=

mutants: $(STAMP) ## run mutation testing on the numeric core (slow, not in CI)
	$(BIN)/mutmut run $(MUTANTS)
	@$(BIN)/python mk/mutation_score.py mutants
