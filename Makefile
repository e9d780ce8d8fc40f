# The two commands of the README.
.PHONY: all test env

# Create the environment, then run every experiment at thesis settings.
all: env
	.venv/bin/python run_experiments.py --experiment all --workers 2 --overwrite

# Create the environment if it is missing, then run the test suite.
test: env
	.venv/bin/python -m pytest tests

env:
	bash scripts/setup_env.sh
