# The two commands of the README, and the parts of `make all`.
.PHONY: all seed-one test env quick-reference authors clean-stamps

RUN = .venv/bin/python run_experiments.py
PY = .venv/bin/python
# Each part of `make all` leaves a stamp here when it has finished, so that `make all`
# run again after an interruption resumes with the first unfinished part (and a part
# interrupted midway resumes its finished units: the driver's own resumption).
# `make clean-stamps` starts `make all` anew.
STAMPS = runs/make

# The seed-1 runs that the ledger and the READMEs read, in the order their inputs need
# (output_init's seed 1 is its sweep's, below).
SEED_ONE = 5.2.1 5.2.2 5.2.3 5.2.4 E output_init_latent reward_cause \
           novel_controls novel_same_placement novel
# The seed sweeps, the episode-end readings and the benchmarks the READMEs read.
PARTS = $(addprefix $(STAMPS)/,weight-choice $(SEED_ONE) sweep-5.2 sweep-output_init \
          sweep-E episode_end-reward episode_end-true episode_end-readings benchmarks)

# Everything that results/claims/ and the READMEs read, at thesis settings, in resumable
# parts, ending with the ledger and every README (about 10 hours on two cores: the README).
# Not made here: results/E_authors (the C-SWM authors' code, `make authors`),
# results/reruns (seed 1 again on another CPU) and the 5.2.2 sweep under `reward` (below).
all: env $(PARTS)
	$(RUN) --experiment claims --overwrite

# Every experiment once, seed 1 (`--experiment all`), and the ledger of them: a shorter
# regeneration that leaves the sweeps, the episode-end readings and the benchmarks as
# committed.
seed-one: env
	$(RUN) --experiment all --workers 2 --overwrite

$(STAMPS)/%: | env
	$(RUN) --experiment $* --workers 2 --overwrite
	mkdir -p $(STAMPS) && touch $@

# The second arm's weight, measured on training placements (its config names the choice).
$(STAMPS)/weight-choice: | env
	$(PY) scripts/choose_same_placement_weight.py
	mkdir -p $(STAMPS) && touch $@

$(STAMPS)/sweep-5.2: | env
	$(RUN) --experiment 5.2 --seeds 1-5 --workers 2
	mkdir -p $(STAMPS) && touch $@

$(STAMPS)/sweep-output_init: | env
	$(RUN) --experiment output_init --seeds 1-5 --workers 2
	mkdir -p $(STAMPS) && touch $@

$(STAMPS)/sweep-E: | env
	$(RUN) --experiment E --seeds 1-5 --variants cswm --workers 2
	mkdir -p $(STAMPS) && touch $@

# How an imagined episode ends: 5.2.2 and 5.2.4 under the other two readings
# (results/episode_end/README.md). The 5.2.2 sweep under `reward` stays as committed: its
# inputs were the state sweep's 5.2.1 models, which that sweep's rerun replaces.
$(STAMPS)/episode_end-reward: $(STAMPS)/5.2.2 $(STAMPS)/5.2.4
	$(RUN) --experiment 5.2.2 --episode-end reward --inputs results --out results/episode_end/reward --workers 2 --overwrite
	$(RUN) --experiment 5.2.4 --episode-end reward --inputs results --out results/episode_end/reward --workers 2 --overwrite
	mkdir -p $(STAMPS) && touch $@

$(STAMPS)/episode_end-true: $(STAMPS)/5.2.2 $(STAMPS)/5.2.4
	$(RUN) --experiment 5.2.2 --episode-end true --inputs results --out results/episode_end/true --workers 2 --overwrite
	$(RUN) --experiment 5.2.4 --episode-end true --inputs results --out results/episode_end/true --workers 2 --overwrite
	mkdir -p $(STAMPS) && touch $@

$(STAMPS)/episode_end-readings: $(STAMPS)/episode_end-reward $(STAMPS)/episode_end-true
	$(PY) scripts/episode_end_readings.py
	$(PY) scripts/novel_negatives.py
	mkdir -p $(STAMPS) && touch $@

# The benchmarks that run in .venv (step_speed needs the authors' PyTorch: `make authors`).
$(STAMPS)/benchmarks: | env
	$(PY) benchmarks/epoch_speed.py
	$(PY) benchmarks/latent_epoch_speed.py
	$(PY) benchmarks/novel_unit_cost.py
	$(PY) benchmarks/portable_numerics_cost.py
	$(PY) benchmarks/cluster_overhead.py
	$(PY) scripts/run_times.py
	mkdir -p $(STAMPS) && touch $@

clean-stamps:
	rm -rf $(STAMPS)

# The C-SWM authors' code beside ours (results/E_authors) and the PyTorch yardstick
# (results/benchmarks/step_speed.*): their environment, and their code's folder as REPO.
authors: env
	bash scripts/authors_cswm_env.sh
	$(PY) scripts/authors_cswm.py --repo $(REPO)
	$(PY) benchmarks/step_speed.py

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
