# The two commands of the README.
.PHONY: all test env quick-reference

# Create the environment, then run every experiment at thesis settings.
all: env
	.venv/bin/python run_experiments.py --experiment all --workers 2 --overwrite

# Create the environment if it is missing, then run the test suite.
test: env
	.venv/bin/python -m pytest -n 2 --dist loadgroup tests

# Rewrite the regression tests' quick reference in results/quick/ (and only this does):
# the quick 5.2.1 sweep over seeds 1-2, then every experiment at quick sizes, ending with
# the claims ledger of them all (results/quick/claims/, read from this run's sweep too).
quick-reference: env
	.venv/bin/python run_experiments.py --experiment 5.2.1 --quick --seeds 1-2 --overwrite --out results/quick
	.venv/bin/python run_experiments.py --experiment all --quick --workers 2 --overwrite --out results/quick

env:
	bash scripts/setup_env.sh
